"""benchmarks/recipe_run.py: each candidate is the reference recipe with its one change,
read on validation alone, after what it needs of the benchmark's own run."""

import sys

from benchmarks.support.steps import Step, run_steps
from tests.conftest import load_benchmark


def test_each_candidate_is_the_reference_with_one_change_read_on_validation(tmp_path):
    plan = load_benchmark("recipe_run")
    steps = {s.name: s for s in plan.plan(tmp_path / "v3", tmp_path / "d.h5",
                                          all_candidates=True)}
    reference = ["train.py", "experiment=benchmark_schema2_1", "data.split.fold=0"]
    for name, changes in plan.CANDIDATES.items():
        command = steps[f"train_{name}"].command[1:]
        assert command[:3] == reference and command[3:3 + len(changes)] == changes
        # each looks 6 epochs past its best, unless its change is how long it looks
        own = [c for c in changes if c.startswith("trainer.patience=")]
        assert command[3 + len(changes):] == [*([] if own else ["trainer.patience=6"]),
                                             "trainer.progress=false",
                                             f"hydra.run.dir={tmp_path / 'v3' / name}"]
        # on a fresh machine, after the records are generated
        assert steps[f"train_{name}"].after == (tmp_path / "d.h5",)
    scorings = [s for s in steps.values() if "benchmarks/diagnosis.py" in s.command]
    assert len(scorings) == len(plan.CANDIDATES) + 5
    for s in scorings:  # no test record is read for a choice
        assert "--on-validation" in s.command and s.command.count("--methods") == 1
    # the reference's own steps wait on the benchmark's run having finished it
    assert steps["val_reference"].after == (
        plan.REFERENCE / "train_fold0" / "test_metrics.json",)
    assert steps["val_ensemble"].command[-3] == str(
        tmp_path / "v3" / "reference_seed1" / "checkpoints" / "best.pt")
    assert set(steps["choice"].after) == {f"val_{n}" for n in (
        "reference", *plan.CANDIDATES, "ensemble")}
    # the speed-invariant levels are judged on the split by operating condition, apart
    assert steps["choice_operating"].after == ("val_operating", "val_operating_invariant")
    # each candidate read as soon as it is trained: its reading before the next training
    names = list(steps)
    for name in plan.CANDIDATES:
        after = names[names.index(f"train_{name}") + 1:]
        following = next((n for n in after if n.startswith("train_")), None)
        assert following is None or after.index(f"val_{name}") < after.index(following)


def test_the_candidates_already_measured_are_not_trained_again_unless_asked(tmp_path):
    """docs/TRAINING.md records their figures: a machine that lost their outputs does not
    spend hours making them again, and the choice reads the others beside the reference."""
    plan = load_benchmark("recipe_run")
    steps = {s.name: s for s in plan.plan(tmp_path / "v3", tmp_path / "d.h5",
                                          more_records=True)}
    left = [n for n in plan.CANDIDATES if n not in plan.MEASURED]
    assert left and set(plan.MEASURED) < set(plan.CANDIDATES)
    trained = {n[len("train_"):] for n in steps if n.startswith("train_")}
    assert trained == {*left, "more", "operating_invariant"}
    for gone in ("val_ensemble", "val_joint", *(f"val_{n}" for n in plan.MEASURED)):
        assert gone not in steps
    assert set(steps["choice"].after) == {f"val_{n}" for n in ("reference", *left, "more")}
    names = list(steps)
    assert names[0] == "val_reference"  # what each candidate is judged against, first
    # the more records generated after the benchmark's own (not beside them), right
    # before the candidate that trains on them, after the other candidates' trainings
    assert steps["generate_more"].after == (tmp_path / "d.h5",)
    assert names.index("generate_more") == names.index("train_more") - 2
    assert names.index("learning_curve") == names.index("generate_more") - 1
    assert max(names.index(f"train_{n}") for n in left) < names.index("generate_more")
    assert steps["train_more"].after == (tmp_path / "d.h5", "measure_more")


def test_a_step_waits_on_a_file_another_run_makes(tmp_path):
    made = tmp_path / "made.json"
    done = tmp_path / "done"
    step = Step("s", [sys.executable, "-c", f"open({str(done)!r}, 'w')"], done, (made,))
    assert run_steps([step], lanes=1, root=tmp_path, poll_s=0.05) == 1  # not there: said
    made.write_text("{}")
    assert run_steps([step], lanes=1, root=tmp_path, poll_s=0.05) == 0 and done.is_file()


def test_with_the_benchmark_the_candidates_come_before_its_long_scorings(
        tmp_path, monkeypatch):
    """Before the recipe of record is written, the schema-2.1 run's steps."""
    plan = load_benchmark("recipe_run")
    monkeypatch.setattr(plan, "OVERLAY", tmp_path / "absent.yaml")
    names = [s.name for s in plan.plan(tmp_path / "v3", tmp_path / "d.h5",
                                       with_benchmark=True)]
    alone = [s.name for s in plan.plan(tmp_path / "v3", tmp_path / "d.h5")]
    assert names[:4] == ["generate", "train_fold0", "cnn_fold0", "train_operating"]
    assert names[4:4 + len(alone)] == alone
    first_baselines = names.index("baselines_fold0")
    assert all(not n.startswith(("train_", "cnn_", "val_")) for n in names[first_baselines:])
    assert names[-1] == "encoder_axis" and len(set(names)) == len(names) == len(alone) + 27


def test_more_records_are_generated_of_other_units_and_trained_on_beside_the_first(tmp_path):
    plan = load_benchmark("recipe_run")
    plain = [s.name for s in plan.plan(tmp_path / "v3", tmp_path / "d.h5",
                                       all_candidates=True)]
    steps = plan.plan(tmp_path / "v3", tmp_path / "d.h5", more_records=True,
                      all_candidates=True)
    names = [s.name for s in steps]
    assert set(names) - set(plain) == {"generate_more", "measure_more", "train_more",
                                       "val_more"}
    by_name = {s.name: s for s in steps}
    generate = by_name["generate_more"]
    assert "dataset.seed=2027" in generate.command and generate.done == plan.MORE
    assert names.index("generate_more") == names.index("learning_curve") + 1
    measure = by_name["measure_more"]  # once, ahead of the training and its resumptions
    assert measure.after == ("generate_more",) and str(plan.MORE) in measure.command
    assert measure.command[measure.command.index("--summary") + 1] == str(measure.done)
    train = by_name["train_more"]
    assert train.after == (tmp_path / "d.h5", "measure_more")
    assert f"+data.extra_train_paths=[{plan.MORE}]" in train.command
    assert "data.split.fold=0" in train.command  # validated on fold 0's units, as the rest
    assert by_name["val_more"].after == ("train_more",)
    assert "val_more" in by_name["choice"].after


def test_once_the_recipe_of_record_is_written_the_queue_holds_its_run_once(
        tmp_path, monkeypatch):
    """With configs/experiment/benchmark_v3.yaml, --with-benchmark queues the run of
    record (benchmarks/v3_run.py) after the candidates: every step once, the records'
    steps the candidates share not twice, its joins last."""
    import benchmarks.v3_run as record

    plan = load_benchmark("recipe_run")
    overlay = tmp_path / "benchmark_v3.yaml"
    overlay.write_text(f"data:\n  extra_train_paths: [{record.MORE}]\n")
    monkeypatch.setattr(record, "OVERLAY", overlay)
    monkeypatch.setattr(plan, "OVERLAY", overlay)
    steps = plan.plan(tmp_path / "v3", tmp_path / "d.h5", with_benchmark=True,
                      more_records=True)
    names = [s.name for s in steps]
    assert len(set(names)) == len(names)
    assert names.count("generate_more") == 1 and "train_v3_fold0" in names
    alone = [s.name for s in plan.plan(tmp_path / "v3", tmp_path / "d.h5",
                                       more_records=True)]
    assert names[4:4 + len(alone)] == alone  # the candidates first, as before
    assert not [n for n in names if n.startswith(("merge_", "spread", "encoder_axis"))]
    assert names[-1] == "record_encoder_axis"
    assert names.index("record_fold0") > names.index("baselines_operating")
    for i, name in enumerate(names):  # everything a step waits on comes before it
        for after in steps[i].after:
            if isinstance(after, str):
                assert names.index(after) < i, (name, after)
