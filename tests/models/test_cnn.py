"""The 1D-CNN (models/learned/cnn1d.py), its training loop (models/learned/training.py),
checkpoints (models/learned/checkpoint.py) and its diagnoser
(models/learned/cnn_diagnoser.py)."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from datasets.features import window_starts
from datasets.torch_dataset import IASDataset
from models.base import Records
from models.learned.checkpoint import load_checkpoint, save_checkpoint
from models.learned.cnn1d import WDCNN, masked_shares
from models.learned.cnn_diagnoser import CNNDiagnoser
from models.learned.training import (
    ArrayItems,
    Fitter,
    carve_validation,
    diagnosis_loss,
    evaluate_records,
)
from models.metrics import evaluate

FS, N_SAMPLES = 5120.0, 1024
FREQS = np.array([170.0, 290.0, 410.0, 530.0, 650.0, 770.0])
CLASSES = [0, 1, 2, 4, 8, 16, 32, 9, 18, 36, 24]


def learnable(n: int, seed: int = 0):
    """Records whose classes can be learnt: kind k adds a sine at FREQS[k] (1 % of the IAS).

    Contributions are each kind's share of the sines' power.
    """
    rng = np.random.default_rng(seed)
    cid = rng.choice(CLASSES, n)
    kinds = ((cid[:, None] >> np.arange(6)) & 1).astype(bool)
    t = np.arange(N_SAMPLES) / FS
    amp = rng.uniform(0.5, 1.5, (n, 6)) * kinds
    phase = rng.uniform(0, 2 * np.pi, (n, 6, 1))
    x = (amp[:, :, None] * np.sin(2 * np.pi * FREQS[None, :, None] * t + phase)).sum(1)
    x += 0.5 * rng.standard_normal((n, N_SAMPLES))
    omega = rng.choice([10.0, 13.0, 16.0, 19.0], n)
    power = amp ** 2
    contributions = np.where(kinds, power / np.maximum(power.sum(1, keepdims=True), 1e-12), 0)
    return Records(omega[:, None] * (1 + 0.01 * x), FS), \
        {"kinds": kinds, "contributions": contributions}, cid


@pytest.fixture(autouse=True, scope="module")
def one_thread(torch_one_thread):
    """Every test here runs torch on one thread (tests/conftest.py)."""


@pytest.fixture(scope="module")
def fitted():
    records, labels, cid = learnable(160, seed=0)
    diag = CNNDiagnoser(epochs=8, batch_size=16, lr=3e-3, patience=None, device="cpu")
    return diag.fit(records, labels), cid


def test_network_shapes_and_minimum_length():
    net = WDCNN()
    assert net.min_length() == 512  # 64-sample kernel, stride 16, five poolings by 2
    assert net.output_length(512) == 1 and net.output_length(511) == 0
    assert net.n_params() == trunk_params(64, (16, 32, 64, 64, 64)) == 41472
    net.eval()
    for length in (512, 3001):
        presence, contribution = net(torch.randn(3, 1, length))
        assert presence.shape == contribution.shape == (3, 6)
    with pytest.raises(ValueError, match="input length = 511: the CNN needs inputs of at "
                                         "least 512 samples"):
        net(torch.randn(2, 1, 511))
    with pytest.raises(ValueError, match=r"accepted \(batch, 1, length\)"):
        net(torch.randn(2, 1024))
    with pytest.raises(ValueError, match="input_length = 100: .* at least 512"):
        WDCNN(input_length=100)
    small = WDCNN(first_kernel=32, first_stride=8, channels=(8, 16, 16, 16))
    assert small.min_length() == 128 and small.output_length(128) == 1
    for kwargs, field in (({"kernel_size": 4}, "kernel_size"), ({"channels": ()}, "channels"),
                          ({"first_stride": 0}, "first_stride"), ({"dropout": 1.0}, "dropout")):
        with pytest.raises(ValueError, match=field):
            WDCNN(**kwargs)


def trunk_params(first_kernel, channels, kernel=3, hidden=100, kinds=6, extra=0):
    """The weights of a WDCNN without branches, counted from its layers' shapes: the
    convolutions (no bias), a weight and a bias per batch-norm channel, the shared layer
    (its input the last channels, plus ``extra`` features) and the two heads."""
    convs = first_kernel * channels[0] + sum(
        kernel * c_in * c_out for c_in, c_out in zip(channels[:-1], channels[1:], strict=True))
    return (convs + 2 * sum(channels) + (channels[-1] + extra + 1) * hidden
            + 2 * (hidden + 1) * kinds)


def test_n_params_counts_the_weights_of_the_layers():
    small = WDCNN(first_kernel=32, first_stride=8, channels=(8, 16, 16, 16))
    # 256 + 384 + 768 + 768 (convolutions), 112 (batch norm), 1700 (shared), 1212 (heads)
    assert small.n_params() == trunk_params(32, (8, 16, 16, 16)) == 5200
    # A spectral branch of 400 bins: convolutions 5 bins wide 1 -> 4 -> 4 channels with
    # their batch norms, two poolings by 2 then a 400 -> 100 layer; three scalars'
    # batch norm; the shared layer reads 16 + 100 + 3 features.
    branch = 5 * 4 + 8 + 5 * 4 * 4 + 8 + (4 * 400 // 4 + 1) * 100
    both = WDCNN(first_kernel=32, first_stride=8, channels=(8, 16, 16, 16),
                 input_length=1024, spectrum_bins=400, spectrum_channels=(4, 4), n_scalars=3)
    assert both.n_params() == trunk_params(32, (8, 16, 16, 16), extra=100 + 3) + branch + 6
    small.presence.requires_grad_(False)  # a frozen head is left out, unless asked for
    assert small.n_params() == 5200 - (100 + 1) * 6
    assert small.n_params(trainable_only=False) == 5200


def test_the_spectral_branch_reads_a_log_power_spectrum():
    """A tone on bin k of a Hann window puts 2/3 of its power there (bins k-1, k, k+1
    hold 1/16 : 1/4 : 1/16 of |A|^2), so the branch reads 10 log10(2/3) dB at index k - 1
    (DC is left out) and the floor far from it; the dB are relative, so scale-free."""
    length, k, floor = 1024, 100, -60.0
    net = WDCNN(first_kernel=32, first_stride=8, channels=(8, 16, 16, 16), input_length=length,
                spectrum_bins=256, spectrum_floor_db=floor, spectrum_channels=(4, 4))
    n = np.arange(length)
    tone = np.cos(2 * np.pi * k * n / length)
    x = torch.tensor(np.stack([tone, 1e-3 * tone]), dtype=torch.float32)[:, None]
    s = net.log_spectrum(x)
    assert s.shape == (2, 1, 256)
    torch.testing.assert_close(s[0], s[1], atol=1e-4, rtol=0)
    expected = (10 * np.log10(2 / 3) - floor) / -floor
    assert int(s[0, 0].argmax()) == k - 1
    assert s[0, 0, k - 1].item() == pytest.approx(expected, abs=0.01)
    far = np.r_[0:k - 4, k + 3:256]
    assert s[0, 0, far].max().item() == 0.0  # leakage-free: the floor
    presence, contribution = net.eval()(x)
    assert presence.shape == contribution.shape == (2, 6)
    assert net.n_params() > WDCNN(first_kernel=32, first_stride=8,
                                  channels=(8, 16, 16, 16)).n_params()


def test_segments_average_the_log_spectrum_and_shrink_its_scatter():
    """With spectrum_segment the branch reads the mean of its segments' log spectra. For
    white Gaussian noise one periodogram bin is exponential, so its dB scatter by
    10 / ln 10 * pi / sqrt(6) = 5.57 dB; the mean over K independent segments (hop =
    segment: no overlap) scatters by 5.57 / sqrt(K) dB."""
    segment, k, floor = 1024, 16, -200.0
    common = {"first_kernel": 32, "first_stride": 8, "channels": (8, 16, 16, 16),
              "spectrum_bins": 400, "spectrum_floor_db": floor, "spectrum_channels": (4, 4)}
    one = WDCNN(**common, input_length=segment)
    many = WDCNN(**common, spectrum_segment=segment, spectrum_hop=segment)
    x = torch.randn(8, 1, k * segment, generator=torch.Generator().manual_seed(0))
    by_segment = torch.stack([one.log_spectrum(x[..., i * segment:(i + 1) * segment])
                              for i in range(k)]).mean(0)
    torch.testing.assert_close(many.log_spectrum(x), by_segment, atol=1e-5, rtol=0)
    scatter = 5.57 / -floor  # [dB] in the branch's units
    # the dB re total power move with each segment's power: deviations from the bin mean
    assert one.log_spectrum(x[..., :segment]).std().item() == \
        pytest.approx(scatter, rel=0.05)
    assert many.log_spectrum(x).std().item() == pytest.approx(scatter / np.sqrt(k), rel=0.08)
    # any input of at least one segment; a tail shorter than a hop is left out
    assert many.fixed_length is None and many.min_length() == segment
    assert many.used_length(3 * segment + 100) == 3 * segment
    torch.testing.assert_close(many.log_spectrum(x[..., :3 * segment + 100]),
                               many.log_spectrum(x[..., :3 * segment]))
    with pytest.raises(ValueError, match="input length = 1000: the spectral branch needs at "
                                         "least one segment, spectrum_segment = 1024"):
        many(x[..., :1000])
    with pytest.raises(ValueError, match=r"spectrum_hop = 2048: accepted an integer, 1 <= "
                                         r"hop <= spectrum_segment = 1024"):
        WDCNN(**common, spectrum_segment=segment, spectrum_hop=2048)
    with pytest.raises(ValueError, match=r"spectrum_bins = 400: accepted 1 <= bins <= "
                                         r"spectrum_segment // 2 = 256"):
        WDCNN(**common, spectrum_segment=512)
    with pytest.raises(ValueError, match="spectrum_hop = 8: accepted only with a "
                                         "spectrum_segment"):
        WDCNN(**common, input_length=segment, spectrum_hop=8)


def test_the_spectral_branch_checks_its_settings():
    base = {"first_kernel": 32, "first_stride": 8, "channels": (8, 16, 16, 16)}
    with pytest.raises(ValueError, match="input_length = None: the spectral branch"):
        WDCNN(**base, spectrum_bins=64)
    with pytest.raises(ValueError, match=r"spectrum_bins = 600: accepted 1 <= bins <= "
                                         r"input_length // 2 = 512"):
        WDCNN(**base, spectrum_bins=600, input_length=1024)
    with pytest.raises(ValueError, match="spectrum_floor_db = 3.0: accepted -200 <= dB < 0"):
        WDCNN(**base, spectrum_bins=64, spectrum_floor_db=3.0, input_length=1024)
    with pytest.raises(ValueError, match="spectrum_bins = -1: accepted an integer >= 0"):
        WDCNN(**base, spectrum_bins=-1)
    net = WDCNN(**base, spectrum_bins=64, input_length=1024)
    with pytest.raises(ValueError, match="input length 2048: the spectral branch takes "
                                         "exactly input_length = 1024"):
        net(torch.randn(2, 1, 2048))


def test_a_diagnoser_with_the_spectral_branch_saves_and_reloads(tmp_path):
    records, labels, _ = learnable(24, seed=6)
    net = {"first_kernel": 32, "first_stride": 8, "channels": (8, 16, 16, 16),
           "spectrum_bins": 128, "spectrum_channels": (4, 4)}
    diag = CNNDiagnoser(epochs=1, batch_size=8, device="cpu", net=net).fit(records, labels)
    assert diag.model_.spectrum_bins == 128 and diag.net == net  # the argument is kept
    loaded = CNNDiagnoser.from_checkpoint(diag.save(tmp_path / "cnn.pt"), device="cpu")
    assert loaded.model_.input_length == N_SAMPLES
    np.testing.assert_array_equal(loaded.predict(records).scores, diag.predict(records).scores)


def test_contributions_are_shares_of_the_kinds_present():
    logits = torch.randn(3, 6, requires_grad=True)
    present = torch.tensor([[1, 0, 1, 0, 0, 0], [0] * 6, [1] * 6]).bool()
    shares = masked_shares(logits, present)
    assert torch.all(shares[~present] == 0)
    torch.testing.assert_close(shares.sum(1), torch.tensor([1.0, 0.0, 1.0]))
    shares.pow(2).sum().backward()
    assert torch.isfinite(logits.grad).all() and torch.all(logits.grad[1] == 0)


def test_the_loss_masks_absent_kinds_and_missing_labels():
    presence = torch.zeros(2, 6)
    contribution = torch.zeros(2, 6)  # equal shares over the kinds present
    kinds = torch.tensor([[1, 1, 0, 0, 0, 0], [0, 0, 0, 1, 1, 1]]).float()
    truth = torch.tensor([[0.9, 0.1, 0.7, 0, 0, 0], [np.nan] * 6]).float()
    total, bce, contrib = diagnosis_loss(presence, contribution, kinds, truth, 2.0)
    assert bce.item() == pytest.approx(np.log(2))
    # only record 0's two present kinds count: ((0.5-0.9)^2 + (0.5-0.1)^2) / 2
    assert contrib.item() == pytest.approx(0.16)
    assert total.item() == pytest.approx(np.log(2) + 2 * 0.16)


def test_records_without_contribution_labels_are_left_out_of_the_mae():
    from models.base import Diagnosis

    kinds = np.array([[1, 1, 0, 0, 0, 0], [1, 0, 0, 0, 0, 0]], bool)
    d = Diagnosis(kinds=kinds, scores=kinds * 0.9, contributions=np.where(
        kinds, [[0.5, 0.5, 0, 0, 0, 0], [1, 0, 0, 0, 0, 0]], 0.0))
    truth = np.array([[0.7, 0.3, 0, 0, 0, 0], [np.nan] * 6])
    agg = {"diagnosis": d, "kinds": kinds, "contributions": truth}
    assert evaluate_records(agg)["contribution_mae"] == pytest.approx(0.2)
    agg["contributions"] = np.array([[0.7, 0.3, 0, 0, 0, 0], [0.6, 0.4, 0, 0, 0, 0]])
    agg["kinds"] = np.array([[1, 1, 0, 0, 0, 0], [1, 1, 0, 0, 0, 0]], bool)  # 1 is wrong
    scores = evaluate_records(agg)
    # right: |0.5-0.7| + |0.5-0.3| over 2; wrong: |1-0.6| + |0-0.4| over 2; all: over 4
    assert scores["contribution_mae_right"] == pytest.approx(0.2)
    assert scores["contribution_mae_wrong"] == pytest.approx(0.4)
    assert scores["contribution_mae"] == pytest.approx(0.3)
    agg["kinds"], agg["contributions"] = kinds, np.full((2, 6), np.nan)
    scores = evaluate_records(agg)
    assert np.isnan(scores["contribution_mae"]) and scores["exact_match"] == 1.0


def test_carved_validation_is_stratified_and_keeps_every_class_in_training():
    cid = np.array([0] * 10 + [1] * 5 + [2])
    train, val = carve_validation(cid, 0.25, seed=3)
    assert np.intersect1d(train, val).size == 0 and np.union1d(train, val).size == cid.size
    assert val.size == 4 and set(cid[train]) == {0, 1, 2}
    assert np.sum(cid[val] == 0) >= 2 and np.sum(cid[val] == 1) >= 1


def test_a_few_epochs_lower_the_loss_and_beat_chance(fitted):
    diag, cid = fitted
    history = diag.history_
    assert history[-1]["train_loss"] < 0.5 * history[0]["train_loss"]
    assert history[-1]["val_loss"] < history[0]["val_loss"]
    records, labels, cid_test = learnable(80, seed=1)
    d = diag.predict(records)
    assert d.kinds.shape == d.scores.shape == d.contributions.shape == (80, 6)
    assert np.all((d.scores >= 0) & (d.scores <= 1))
    assert np.all(d.contributions[~d.kinds] == 0)
    np.testing.assert_allclose(d.contributions.sum(1)[d.kinds.any(1)], 1.0, rtol=1e-5)
    result = evaluate(d, labels["kinds"], labels["contributions"])
    classes, counts = np.unique(cid, return_counts=True)
    chance = float(np.mean(cid_test == classes[np.argmax(counts)]))
    # measured: exact match 0.88, macro-F1 0.95, contribution MAE 0.04; chance 0.09
    assert result["exact_match"] >= max(3 * chance, 0.5), (result, chance)
    assert result["macro_f1"] > 0.7
    assert result["contribution_mae"] < 0.3


def test_training_stops_early_without_improvement():
    records, labels, _ = learnable(16, seed=6)
    x, owner = CNNDiagnoser().preprocess(records)
    items = ArrayItems(x, labels["kinds"], labels["contributions"], owner)
    loader = torch.utils.data.DataLoader(items, batch_size=8)
    torch.manual_seed(0)
    net = WDCNN(channels=(4, 4, 4, 4, 4), hidden=8)
    rows = []
    fitter = Fitter(net, torch.optim.SGD(net.parameters(), lr=1e-3), device=torch.device("cpu"),
                    max_epochs=10, patience=2, min_delta=10.0)  # nothing beats epoch 1
    fitter.fit(loader, loader, on_epoch=lambda f, row, improved: rows.append(improved))
    assert rows == [True, False, False] and fitter.stopped_early and fitter.best_epoch == 1
    assert fitter.epoch == 3 and len(fitter.history) == 3


def test_same_seed_same_model_and_a_saved_model_predicts_the_same(fitted, tmp_path):
    records, labels, _ = learnable(40, seed=2)
    kw = dict(epochs=2, batch_size=16, device="cpu", net={"channels": (8, 16, 16, 16, 16)})
    a = CNNDiagnoser(**kw).fit(records, labels).predict(records)
    b = CNNDiagnoser(**kw).fit(records, labels).predict(records)
    np.testing.assert_array_equal(a.scores, b.scores)
    other = CNNDiagnoser(**kw, seed=1).fit(records, labels).predict(records)
    assert not np.array_equal(a.scores, other.scores)

    diag, _ = fitted
    path = diag.save(tmp_path / "cnn.pt")
    loaded = CNNDiagnoser.from_checkpoint(path, device="cpu")
    np.testing.assert_array_equal(loaded.predict(records).scores, diag.predict(records).scores)
    np.testing.assert_array_equal(loaded.thresholds_, diag.thresholds_)


def test_windows_the_order_domain_and_tuned_thresholds():
    records, labels, _ = learnable(24, seed=4)
    net = {"first_kernel": 32, "first_stride": 8, "channels": (8, 16, 16, 16)}
    windowed = CNNDiagnoser(window=512, hop=256, epochs=1, device="cpu", net=net,
                            threshold="val", val_fraction=0.25)
    items, owner = windowed.preprocess(records)
    assert items.shape == (24 * 3, 512) and np.array_equal(owner, np.repeat(np.arange(24), 3))
    d = windowed.fit(records, labels).predict(records)
    assert d.kinds.shape == (24, 6) and windowed.thresholds_.shape == (6,)
    order = CNNDiagnoser(order_domain=True, samples_per_rev=1024, length=256, epochs=1,
                         device="cpu", net=net)
    items, _ = order.preprocess(records)
    assert items.shape == (24, 256)
    np.testing.assert_allclose(items.mean(1), 0, atol=1e-6)  # standardized
    assert order.fit(records, labels).predict(records).kinds.shape == (24, 6)

    # length=None with windows: each record gives every window its own length holds
    # (faster records turn more revolutions), and its scores are the windows' mean
    from sim.analysis import angular_resample

    whole = CNNDiagnoser(order_domain=True, samples_per_rev=1024, window=256, hop=128,
                         epochs=1, device="cpu", net=net)
    items, owner = whole.preprocess(records)
    sizes = [angular_resample(x, x, records.fs, 1024)[1].size for x in records.signals]
    expected = [window_starts(n, 256, 128).size for n in sizes]
    assert len(set(expected)) > 1 and np.bincount(owner).tolist() == expected
    whole.fit(records, labels)
    with torch.no_grad():
        logits, _ = whole.model_(torch.from_numpy(items[owner == 0])[:, None])
    np.testing.assert_allclose(whole.predict(records).scores[0],
                               torch.sigmoid(logits).double().mean(0).numpy(), rtol=1e-5)


def test_whole_records_are_read_at_once_batched_by_length(tmp_path):
    """whole=True: one input per record at its own length (order domain: faster records
    are longer), cut to one segment plus whole hops; the scores are the network's on that
    input, in the records' order, however the lengths batch."""
    from sim.analysis import angular_resample

    records, labels, _ = learnable(24, seed=7)
    net = {"first_kernel": 32, "first_stride": 8, "channels": (8, 16, 16, 16),
           "spectrum_bins": 64, "spectrum_channels": (4, 4), "spectrum_segment": 256,
           "spectrum_hop": 32}
    diag = CNNDiagnoser(order_domain=True, samples_per_rev=1024, length=320, whole=True,
                        epochs=1, batch_size=5, device="cpu", net=net).fit(records, labels)
    assert diag.input_length_ == 320  # trained on crops of one length
    items = diag.whole_records(records)
    sizes = [angular_resample(x, x, records.fs, 1024)[1].size for x in records.signals]
    assert [v.size for v in items] == [256 + (n - 256) // 32 * 32 for n in sizes]
    assert len({v.size for v in items}) > 1
    scores = diag.predict(records).scores
    with torch.no_grad():
        for i in (0, 7, 23):
            logits, _ = diag.model_(torch.from_numpy(items[i])[None, None])
            np.testing.assert_allclose(scores[i], torch.sigmoid(logits)[0].double().numpy(),
                                       rtol=1e-5)
    loaded = CNNDiagnoser.from_checkpoint(diag.save(tmp_path / "cnn.pt"), device="cpu")
    assert loaded.whole  # its batches are larger: equal up to float rounding
    np.testing.assert_allclose(loaded.predict(records).scores, scores, rtol=1e-6)

    fixed = CNNDiagnoser(whole=True, epochs=1, device="cpu",
                         net={**net, "spectrum_segment": None, "spectrum_hop": None})
    with pytest.raises(ValueError, match="whole = True: this network takes inputs of exactly "
                                         "1024 samples only"):
        fixed.fit(records, labels).predict(records)
    loaded.window = 256
    with pytest.raises(ValueError, match="whole = True with window = 256: accepted one"):
        loaded.predict(records)


def test_thresholds_retuned_on_records_read_whole_are_the_f1_best_on_those_scores():
    from sklearn.metrics import f1_score

    records, labels, _ = learnable(30, seed=8)
    net = {"first_kernel": 32, "first_stride": 8, "channels": (8, 16, 16, 16),
           "spectrum_bins": 64, "spectrum_channels": (4, 4), "spectrum_segment": 256,
           "spectrum_hop": 32}
    diag = CNNDiagnoser(length=320, whole=True, epochs=2, batch_size=5, device="cpu",
                        net=net, seed=3).fit(records, labels)
    scores = diag.predict(records).scores
    kinds = np.asarray(labels["kinds"], bool)
    assert diag.tune_thresholds(records, labels) is diag

    def f1(k, threshold):
        return f1_score(kinds[:, k], scores[:, k] > threshold, zero_division=0.0)

    for k in range(6):
        # No cut between (or beyond) the scores does better on F1.
        cuts = np.concatenate([[-1.0, 2.0], np.unique(scores[:, k])])
        assert f1(k, diag.thresholds_[k]) >= max(f1(k, c) for c in cuts) - 1e-12
    assert np.array_equal(diag.predict(records).kinds, scores > diag.thresholds_)
    with pytest.raises(ValueError, match=r"labels\['kinds'\] has shape"):
        diag.tune_thresholds(records, {"kinds": labels["kinds"][:4]})
    with pytest.raises(RuntimeError, match="not fitted"):
        CNNDiagnoser().tune_thresholds(records, labels)


def test_bad_input_raises(fitted, tmp_path):
    records, labels, _ = learnable(12, seed=5)
    with pytest.raises(ValueError, match=r"labels\['kinds'\] has shape"):
        CNNDiagnoser(epochs=1).fit(records, {"kinds": labels["kinds"][:5]})
    with pytest.raises(ValueError, match="length = 256: the CNN needs inputs of at least 512"):
        CNNDiagnoser(length=256, epochs=1, device="cpu").fit(records, labels)
    with pytest.raises(ValueError, match="length = 2048: accepted 1 <= length <= 1024"):
        CNNDiagnoser(length=2048, epochs=1).fit(records, labels)
    with pytest.raises(RuntimeError, match="not fitted"):
        CNNDiagnoser().predict(records)
    diag, _ = fitted
    with pytest.raises(ValueError, match="trained at 5120.0 Hz"):
        diag.predict(Records(records.signals, 2 * FS))
    with pytest.raises(ValueError, match="device = 'tpu'"):
        CNNDiagnoser(epochs=1, device="tpu").fit(records, labels)
    with pytest.raises(FileNotFoundError, match="missing.pt does not exist"):
        load_checkpoint(tmp_path / "missing.pt")
    torch.save({"weights": 1}, tmp_path / "foreign.pt")
    with pytest.raises(ValueError, match="not a CNN checkpoint"):
        load_checkpoint(tmp_path / "foreign.pt")
    save_checkpoint(tmp_path / "bare.pt", {"model": {}})
    with pytest.raises(ValueError, match="holds no 'meta'"):
        CNNDiagnoser.from_checkpoint(tmp_path / "bare.pt")


def test_the_network_reads_scalars_beside_the_signal_and_checks_them():
    net = WDCNN(n_scalars=2)
    x = torch.randn(4, 1, 1024)
    p_logit, c_logit = net(x, torch.randn(4, 2))
    assert p_logit.shape == c_logit.shape == (4, 6)
    net.eval()
    with torch.no_grad():
        s = torch.randn(4, 2)
        a, _ = net(x, s)
        b, _ = net(x, s + torch.tensor([0.0, 5.0]))
    assert not torch.allclose(a, b)  # the scalars reach the heads
    with pytest.raises(ValueError, match=r"scalars = None: this network reads 2 scalars per "
                                         r"input, accepted shape \(4, 2\)"):
        net(x)
    with pytest.raises(ValueError, match=r"scalars = \(4, 3\): this network reads 2"):
        net(x, torch.randn(4, 3))
    with pytest.raises(ValueError, match=r"scalars of shape \(4, 2\): this network reads "
                                         r"none \(n_scalars = 0\)"):
        WDCNN()(x, torch.randn(4, 2))
    with pytest.raises(ValueError, match="n_scalars = -1: accepted an integer >= 0"):
        WDCNN(n_scalars=-1)


def scalar_task(n: int, seed: int = 0):
    """Records whose one fault shows in nothing but the operating condition.

    The signals are noise about the carrier speed, one of two; localized outer-race is
    present exactly where the load is high, ball waviness where the speed is.
    """
    rng = np.random.default_rng(seed)
    omega = rng.choice([10.0, 20.0], n)
    load = rng.choice([20.0, 100.0], n)
    x = omega[:, None] * (1 + 0.01 * rng.standard_normal((n, N_SAMPLES)))
    kinds = np.zeros((n, 6), bool)
    kinds[:, 4] = load > 50
    kinds[:, 2] = omega > 15
    contributions = kinds / np.maximum(kinds.sum(1, keepdims=True), 1)
    return Records(x, FS, np.column_stack([omega * 30 / np.pi * 4, load])), \
        {"kinds": kinds, "contributions": contributions}


def test_a_diagnoser_with_scalars_learns_what_only_they_tell_and_reloads(tmp_path):
    """The load and the mean speed are not in the standardized signal: with the scalars the
    network finds both faults, without them only chance; a reloaded checkpoint reads the
    same scalars and predicts the same."""
    records, labels = scalar_task(96, seed=1)
    test, test_labels = scalar_task(64, seed=2)
    net = {"first_kernel": 32, "first_stride": 8, "channels": (8, 16, 16), "hidden": 32}
    common = dict(epochs=12, batch_size=16, lr=3e-3, patience=None, device="cpu",
                  val_fraction=0.0, net=net)
    with_scalars = CNNDiagnoser(scalars=["mean_speed", "load_torque"], **common)
    with_scalars.fit(records, labels)
    without = CNNDiagnoser(**common).fit(records, labels)
    right = with_scalars.predict(test).kinds == test_labels["kinds"]
    assert right[:, [2, 4]].mean() > 0.95
    chance = (without.predict(test).kinds == test_labels["kinds"])[:, [2, 4]].mean()
    assert chance < 0.75
    assert with_scalars.meta()["net"]["n_scalars"] == 2
    loaded = CNNDiagnoser.from_checkpoint(with_scalars.save(tmp_path / "s.pt"), device="cpu")
    assert list(loaded.scalars) == ["mean_speed", "load_torque"]
    np.testing.assert_allclose(loaded.predict(test).scores, with_scalars.predict(test).scores,
                               rtol=1e-6)
    with pytest.raises(ValueError, match="'load_torque' needs the records' operating "
                                         "conditions"):
        loaded.predict(Records(test.signals, FS))
    with pytest.raises(ValueError, match=r"scalars = \['rpm'\]: accepted distinct names"):
        CNNDiagnoser(scalars=["rpm"], **common).fit(records, labels)


def test_the_network_reads_a_record_spectrum_beside_the_signal_and_checks_it():
    net = WDCNN(record_spectrum_bins=64, spectrum_channels=(4, 8))
    x = torch.randn(3, 1, 1024)
    spec = torch.rand(3, 64)
    net.eval()
    with torch.no_grad():
        a, _ = net(x, record_spectrum=spec)
        b, _ = net(x, record_spectrum=spec.flip(-1))
    assert a.shape == (3, 6) and not torch.allclose(a, b)  # where a bin stands matters
    with pytest.raises(ValueError, match=r"record_spectrum = None: this network reads a "
                                         r"record spectrum of 64 bins per input"):
        net(x)
    with pytest.raises(ValueError, match=r"record_spectrum = \(3, 32\)"):
        net(x, record_spectrum=torch.rand(3, 32))
    with pytest.raises(ValueError, match=r"this network reads none \(record_spectrum_bins"):
        WDCNN()(x, record_spectrum=spec)
    with pytest.raises(ValueError, match="record_spectrum_bins = 4: accepted at least 8"):
        WDCNN(record_spectrum_bins=4, spectrum_channels=(4, 4, 4))


def test_the_network_reads_two_rows_of_record_spectrum_and_checks_them():
    net = WDCNN(record_spectrum_bins=64, spectrum_channels=(4, 8), record_spectrum_inputs=2)
    x, spec = torch.randn(3, 1, 1024), torch.rand(3, 2, 64)
    net.eval()
    with torch.no_grad():
        a, _ = net(x, record_spectrum=spec)
        b, _ = net(x, record_spectrum=spec.flip(1))
    assert a.shape == (3, 6) and not torch.allclose(a, b)  # the rows are told apart
    with pytest.raises(ValueError, match=r"record_spectrum = \(3, 64\): this network reads a "
                                         r"record spectrum of 2 rows of 64 bins per input, "
                                         r"accepted shape \(3, 2, 64\)"):
        net(x, record_spectrum=torch.rand(3, 64))
    with pytest.raises(ValueError, match="record_spectrum_inputs = 3: accepted 1"):
        WDCNN(record_spectrum_bins=64, record_spectrum_inputs=3)


def test_a_diagnoser_reads_the_healthy_residual_as_the_dataset_does_and_reloads(
        single_fault_dataset, tmp_path):
    """With a healthy reference the diagnoser's second row is the dataset's residual of the
    same record; the checkpoint carries the reference, and a record at a condition it does
    not hold, or without operating conditions, is refused before any work."""
    from datasets.healthy_reference import HealthyReference
    from datasets.store import load_arrays

    spec = {"nfft": 16384, "bins": 128, "floor_db": -60.0}
    reference = HealthyReference.of_files(single_fault_dataset, spec, False, 1024)
    data = load_arrays(single_fault_dataset)
    records, labels = Records.from_arrays(data), {"kinds": data["kinds"]}
    net = {"first_kernel": 32, "first_stride": 16, "channels": (8, 16), "hidden": 16,
           "spectrum_channels": (4, 8)}
    diag = CNNDiagnoser(length=4096, record_spectrum=spec, healthy_reference=reference,
                        epochs=1, batch_size=16, device="cpu", net=net).fit(records, labels)
    assert diag.model_.record_spectrum_inputs == 2
    extra = diag.extra_inputs(records.subset([0, 1]))["record_spectrum"]
    ds = IASDataset(single_fault_dataset, [0, 1], record_spectrum=spec,
                    healthy_reference=reference)
    np.testing.assert_allclose(extra, np.stack([ds[i]["record_spectrum"].numpy()
                                                for i in range(2)]), atol=1e-6)
    loaded = CNNDiagnoser.from_checkpoint(diag.save(tmp_path / "r.pt"), device="cpu")
    np.testing.assert_array_equal(loaded.reference().spectra, reference.spectra)
    np.testing.assert_allclose(loaded.predict(records).scores, diag.predict(records).scores,
                               rtol=1e-6)
    with pytest.raises(ValueError, match=r"healthy_reference: the records' operating "
                                         r"conditions are needed"):
        loaded.predict(Records(records.signals, records.fs))
    moved = Records(records.signals[:2], records.fs, operating=[[700.0, 20.0]] * 2)
    with pytest.raises(ValueError, match=r"\(700 rpm, 20 N m\): the healthy reference holds "
                                         "none"):
        loaded.predict(moved)
    with pytest.raises(ValueError, match="healthy_reference needs record_spectrum"):
        CNNDiagnoser(healthy_reference=reference, epochs=1, device="cpu").fit(records, labels)


@pytest.mark.parametrize("order_domain", [False, True])
def test_the_diagnoser_reads_a_noisy_record_as_the_dataset_serves_it(single_fault_dataset,
                                                                    order_domain):
    """One preprocessing path: for the same noisy records and settings, IASDataset's items
    (training, train.py's evaluation) and CNNDiagnoser's inputs (inference, the benchmark)
    are equal, signal, scalars and both record-spectrum rows, in time and in the order
    domain, where each takes the measured record as its own angle reference."""
    from datasets.healthy_reference import HealthyReference, file_conditions

    records = [0, 5, 17, 40]
    if order_domain:
        settings = {"length": 1024, "window": 512, "hop": 256, "order_domain": True,
                    "samples_per_rev": 256}
        spec = {"nfft": 4096, "bins": 64, "floor_db": -60.0}
    else:
        settings = {"length": 4096, "window": 1024, "hop": 512}
        spec = {"nfft": 16384, "bins": 64, "floor_db": -60.0}
    conditions = file_conditions(single_fault_dataset)
    spectra = np.random.default_rng(0).uniform(-90.0, -30.0, (len(conditions), 64))
    reference = HealthyReference(conditions, spectra, spec, order_domain,
                                 settings.get("samples_per_rev", 1024))
    common = {**settings, "normalize": "standardize", "record_spectrum": spec,
              "scalars": ["mean_speed", "log_rms", "load_torque"],
              "healthy_reference": reference}
    ds = IASDataset(single_fault_dataset, records, snr_db=0.0, noise_seed=3, **common)
    measured = np.stack([ds.measured(r)[1] for r in records])
    operating = np.column_stack([ds.table.input_speed_rpm[records],
                                 ds.table.load_torque[records]])
    if order_domain:  # the dataset fits nothing here: each record spans its stored length
        from sim.analysis import angular_resample

        assert [angular_resample(x, x, ds.fs, 256)[1].size for x in measured] == \
            ds.record_lengths.tolist()
    diag = CNNDiagnoser(**common)
    batch = Records(measured, ds.fs, operating)
    inputs, owner = diag.preprocess(batch)
    extras = diag.extra_inputs(batch)
    items = [ds[i] for i in range(len(ds))]
    assert len(items) == len(inputs) > len(records)  # several windows per record
    assert owner.tolist() == [records.index(int(it["record"])) for it in items]
    np.testing.assert_array_equal(inputs, np.stack([it["signal"][0].numpy() for it in items]))
    for name in ("scalars", "record_spectrum"):
        np.testing.assert_array_equal(extras[name][owner],
                                      np.stack([it[name].numpy() for it in items]))
    assert extras["record_spectrum"].shape == (len(records), 2, 64)


def test_the_plateau_criterion_stops_once_the_floor_lr_has_had_its_patience():
    """optimizer.scheduler=plateau's stop: the LR halves after each plateau, and the run
    ends once epochs at the floor have not improved, well before max_epochs."""
    records, labels, _ = learnable(16, seed=6)
    x, owner = CNNDiagnoser().preprocess(records)
    loader = torch.utils.data.DataLoader(
        ArrayItems(x, labels["kinds"], labels["contributions"], owner), batch_size=8)
    torch.manual_seed(0)
    net = WDCNN(channels=(4, 4, 4, 4, 4), hidden=8)
    optimizer = torch.optim.SGD(net.parameters(), lr=1e-3)
    # nothing improves after epoch 1, for the scheduler (threshold 10) and the Fitter alike
    scheduler = torch.optim.lr_scheduler.ReduceLROnPlateau(
        optimizer, factor=0.5, patience=1, threshold=10.0, threshold_mode="abs", min_lr=2.5e-4)
    fitter = Fitter(net, optimizer, scheduler, device=torch.device("cpu"), max_epochs=30,
                    patience=None, min_delta=10.0, stop_at_lr=2.5e-4, plateau_patience=2)
    fitter.fit(loader, loader)
    lrs = [row["lr"] for row in fitter.history]
    # 1e-3 for epochs 1-3 (two bad epochs exceed patience 1), 5e-4 for 4-5, then the floor
    assert lrs == pytest.approx([1e-3, 1e-3, 1e-3, 5e-4, 5e-4, 2.5e-4, 2.5e-4])
    assert fitter.plateau_reached and fitter.stopped_early and fitter.epoch == 7
    with pytest.raises(ValueError, match="stop_at_lr: accepted with a ReduceLROnPlateau"):
        Fitter(net, optimizer, None, device=torch.device("cpu"), stop_at_lr=1e-5)


def test_a_replayed_validation_loader_reads_its_records_once_and_serves_them_alike(
        single_fault_dataset):
    from models.learned.training import Replayed

    reads = []

    class Counted(IASDataset):
        def __getitem__(self, index):
            reads.append(int(index))
            return super().__getitem__(index)

    ds = Counted(single_fault_dataset, snr_db=0.0, noise_seed=3)
    fresh = [batch["signal"] for batch in torch.utils.data.DataLoader(ds, batch_size=4)]
    reads.clear()
    replayed = Replayed(torch.utils.data.DataLoader(ds, batch_size=4))
    assert len(replayed) == len(fresh)
    for _ in range(3):  # each pass the fresh loader's batches, bit for bit
        before = torch.get_rng_state()
        list(torch.utils.data.DataLoader(ds, batch_size=4))
        fresh_draws = torch.get_rng_state()
        torch.set_rng_state(before)
        del reads[len(reads) - len(ds):]  # the fresh pass's own reads
        served = [batch["signal"] for batch in replayed]
        # and the random stream a fresh pass leaves: training goes on as without replay
        assert torch.equal(torch.get_rng_state(), fresh_draws)
        assert len(served) == len(fresh)
        for a, b in zip(served, fresh, strict=True):
            torch.testing.assert_close(a, b, rtol=0, atol=0)
    assert sorted(reads) == list(range(len(ds)))  # every item read once, over three passes
