"""experiments/fault_response_power.py on a tiny schema-2 file."""

import json

import numpy as np

from tests.conftest import load_experiment
from tests.test_train import schema2_dataset  # noqa: F401 - a fixture


def test_each_faults_response_is_set_against_its_reference(schema2_dataset, tmp_path,  # noqa: F811
                                                            single_fault_dataset, capsys):
    probe = load_experiment("fault_response_power")
    out = tmp_path / "power.json"
    assert probe.main(["--data", str(schema2_dataset), "--records", "3",
                       "--out", str(out)]) == 0
    saved = json.loads(out.read_text())
    assert len(saved["records"]) == 3
    # The first record's figures, computed here from its stored signals and the model.
    import h5py

    import sim
    from datasets.healthy_reference import stored_config
    from datasets.worker import plan_record

    first = saved["records"][0]
    with h5py.File(schema2_dataset, "r") as f:
        plan = plan_record(stored_config(schema2_dataset),
                           int(f["records/index"][first["row"]]))
        reference = f["references"][first["row"]].astype(float)
        signal = f["signals"][first["row"]].astype(float)
    twin = sim.simulate(plan.case.with_faults()).carrier_ias
    response = sim.simulate(plan.case).carrier_ias - twin
    assert abs(first["response_db"]
               - 10 * np.log10(np.var(response) / np.var(reference))) < 1e-9
    assert abs(first["rise_db"] - 10 * np.log10(np.var(signal) / np.var(reference))) < 1e-9
    kinds = {r["kind"] for r in saved["records"]}
    assert all(saved["by_kind"][k]["records"] >= 1 for k in kinds)
    assert probe.main(["--data", str(single_fault_dataset)]) == 2
    assert "holds no references" in capsys.readouterr().err
