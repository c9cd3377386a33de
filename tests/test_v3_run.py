"""benchmarks/v3_run.py, the run of record: the recipe of record on every split, its
networks published before they are scored, each split's table joining the recipe of
record, the reference recipe and the baselines."""

from tests.conftest import load_benchmark


def _plan(tmp_path, monkeypatch, extra=None):
    run = load_benchmark("v3_run")
    overlay = tmp_path / "benchmark_v3.yaml"
    overlay.write_text("data:\n  extra_train_paths: [%s]\n" % (extra or ""))
    monkeypatch.setattr(run, "OVERLAY", overlay)
    published = tmp_path / "docs" / "v3"
    reference = tmp_path / "s21"
    steps = run.plan(tmp_path / "v3", tmp_path / "d.h5", published=published,
                     reference=reference)
    return run, {s.name: s for s in steps}, [s.name for s in steps], published, reference


def test_every_split_trains_the_recipe_of_record_and_scores_its_published_network(
        tmp_path, monkeypatch):
    run, steps, names, published, reference = _plan(tmp_path, monkeypatch)
    splits = [f"fold{k}" for k in run.FOLDS] + ["operating"]
    for split in splits:
        train = steps[f"train_v3_{split}"].command
        experiment = run.RECIPE_OPERATING if split == "operating" else run.RECIPE
        assert f"experiment={experiment}" in train
        if split != "operating":
            assert f"data.split.fold={split[-1]}" in train
        publish = steps[f"publish_v3_{split}"]
        assert publish.after == (f"train_v3_{split}",)
        score = steps[f"cnn_v3_{split}"]
        checkpoint = published / f"cnn_{split}" / "checkpoints" / "best.pt"
        assert publish.done == checkpoint and str(checkpoint) in score.command
        assert score.after == (f"publish_v3_{split}",)
        # the label-free adaptation's row, apart, where the speed is new
        assert ("--cnn-adapt-healthy" in score.command) == (split == "operating")
        # one table of the three, each from its own run on the same test split
        join = steps[f"record_{split}"]
        assert join.command[join.command.index("--out") + 1] == str(published / split)
        sources = join.command[join.command.index("--out") + 2:]
        ours = "cnn,cnn_adapted" if split == "operating" else "cnn"
        assert sources == [f"{tmp_path / 'v3' / f'{split}_cnn' / 'results.json'}:{ours}",
                           f"{reference / f'{split}_cnn' / 'results.json'}:cnn=cnn_reference",
                           str(reference / f"{split}_baselines" / "results.json")]
        assert set(join.after) == {f"cnn_v3_{split}", f"cnn_{split}", f"baselines_{split}"}
    assert set(steps["record_spread"].after) == {f"record_{s}" for s in splits}
    axis = steps["record_encoder_axis"].command
    assert str(published / "cnn_fold0" / "checkpoints" / "best.pt") in axis
    assert axis[axis.index("--methods") + 1:axis.index("--cnn-checkpoint")] == [
        "cnn", "trees", "spectrum_trees"]
    # the schema-2.1 run's own joins are not made: the record's tables hold their rows
    assert not [n for n in names if n.startswith(("merge_", "spread", "encoder_axis"))]
    # every step a step waits on is in the plan, and comes before it
    for i, name in enumerate(names):
        for after in steps[name].after:
            if isinstance(after, str):
                assert names.index(after) < i, (name, after)
    # the lanes take the trainings first and the baselines' long scorings late
    assert names.index("train_v3_fold4") < names.index("baselines_fold0")
    assert "generate_more" not in steps


def test_the_more_records_are_made_first_where_the_overlay_trains_on_them(
        tmp_path, monkeypatch):
    run, steps, names, _, _ = _plan(tmp_path, monkeypatch,
                                    extra="data/benchmark_schema2_1_more.h5")
    assert names[:3] == ["generate", "generate_more", "measure_more"]
    assert steps["train_v3_fold0"].after == ("generate", "measure_more")
    assert steps["generate_more"].done == run.MORE

