"""benchmarks/schema2_1_run.py and benchmarks/support/steps.py: the schema-2.1 benchmark's
steps, what is done skipped, what was stopped resumed, lanes that wait on what each step
needs."""

import sys

import pytest

from benchmarks.support.steps import Step, run_steps
from tests.conftest import load_benchmark


def test_the_plan_skips_what_is_done_and_resumes_what_was_stopped(tmp_path, capsys):
    driver = load_benchmark("schema2_1_run")
    root, data = tmp_path / "run", tmp_path / "d.h5"
    data.write_bytes(b"")
    (root / "train_fold0" / "checkpoints").mkdir(parents=True)
    (root / "train_fold0" / "checkpoints" / "last.pt").write_bytes(b"")
    (root / "fold1_baselines").mkdir(parents=True)
    (root / "fold1_baselines" / "args.json").write_text("{}")
    (root / "train_fold2").mkdir(parents=True)
    (root / "train_fold2" / "test_metrics.json").write_text("{}")
    steps = {s.name: s for s in driver.plan(root, data)}
    assert len(steps) == 1 + 5 * 4 + 4 + 2
    assert steps["generate"].is_done() and steps["train_fold2"].is_done()
    assert steps["train_fold0"].to_run()[-1] == f"trainer.resume={root / 'train_fold0'}"
    assert "trainer.resume" not in " ".join(steps["train_fold1"].to_run())
    assert steps["baselines_fold1"].to_run()[-1] == "--resume"
    assert "--resume" not in steps["baselines_fold0"].to_run()
    # the CNN is scored apart from the baselines, on the same fold, and the two joined
    cnn, baselines = steps["cnn_fold3"].command, steps["baselines_fold3"].command
    assert cnn[cnn.index("--fold") + 1] == baselines[baselines.index("--fold") + 1] == "3"
    assert "--cnn-whole" in cnn and "--cnn-whole" not in baselines
    assert steps["merge_fold3"].after == ("cnn_fold3", "baselines_fold3")
    # every split's baselines read the same records: one store of their readings
    stores = {s.command[s.command.index("--readings-store") + 1]
              for name, s in steps.items() if name.startswith("baselines_")}
    assert stores == {str(root / "readings")} and "--readings-store" not in cnn
    assert set(steps["spread"].after) == {f"merge_fold{k}" for k in range(5)} | {
        "merge_operating"}
    assert driver.main(["--root", str(root), "--data", str(data), "--dry-run", "--only",
                        "train_fold*"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert [line.split()[:2] for line in out] == [
        ["train_fold0", "resumes"], ["train_fold1", "to"], ["train_fold2", "done"],
        ["train_fold3", "to"], ["train_fold4", "to"]]
    with pytest.raises(SystemExit):
        driver.main(["--root", str(root), "--only", "nothing*"])
    assert "no step matches" in capsys.readouterr().err


def _step(name, tmp_path, after=(), fail=False):
    done = tmp_path / f"{name}.done"
    code = "import sys; sys.exit(3)" if fail else f"open({str(done)!r}, 'w').write('x')"
    return Step(name, [sys.executable, "-c", code], done, tuple(after))


def test_lanes_run_what_is_ready_and_stop_on_a_failure(tmp_path, capsys):
    a, b = _step(tmp_path=tmp_path, name="a"), _step(tmp_path=tmp_path, name="b")
    c = _step(tmp_path=tmp_path, name="c", after=("a", "b"))
    assert run_steps([c, a, b], lanes=2, root=tmp_path, poll_s=0.05) == 0
    assert all(s.is_done() for s in (a, b, c))
    log = capsys.readouterr().out
    assert log.index("c started") > max(log.index("a done"), log.index("b done"))
    assert (tmp_path / "logs" / "c.log").is_file()
    bad = _step(tmp_path=tmp_path, name="bad", fail=True)
    later = _step(tmp_path=tmp_path, name="later", after=("bad",))
    assert run_steps([bad, later], lanes=1, root=tmp_path, poll_s=0.05) == 1
    assert "bad FAILED (exit 3)" in capsys.readouterr().out and not later.is_done()
    # a step whose prerequisite is not run here and not done: said, not waited on forever
    alone = _step(tmp_path=tmp_path, name="alone", after=("bad",))
    assert run_steps([alone], lanes=1, root=tmp_path, poll_s=0.05,
                      waits_on={"bad": bad, "alone": alone}) == 1
    assert "alone waits on ['bad']" in capsys.readouterr().err
