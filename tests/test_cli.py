"""The quadarc command line: reproduce writes what it says, bad arguments exit non-zero."""

import json
import subprocess
import sys

import pytest

from quadarc import FlightResult, cli


def run(*args):
    return subprocess.run([sys.executable, "-m", "quadarc.cli", *args], capture_output=True, text=True)


def test_list_names_the_builtin_scenarios():
    p = run("list")
    assert p.returncode == 0
    assert "paper-simulation" in p.stdout


def test_reproduce_writes_figures_and_tables(tmp_path):
    assert cli.main(["reproduce", "--out", str(tmp_path)]) == 0
    for name in ["fig4_paper_simulation_altitude.png", "fig5_paper_simulation_theta1.png",
                 "paper_simulation_metrics.md", "paper_simulation_metrics.csv", "paper_simulation_metrics.json",
                 "fig6_experiment_z.png", "fig7_experiment_theta1.png", "fig8_experiment_x.png", "fig_hover_thrust.png",
                 "experiment_metrics.md", "experiment_metrics.csv", "experiment_metrics.json",
                 "sensitivity.md", "fig_sensitivity_pid_altitude.png", "noise_study.md", "noise_study.csv",
                 "fig_noise_study.png", "compare.md", "compare.csv", "fig_compare_lift_off_drop.png",
                 "fig_compare_release_drift.png", "fig_compare_recovery.png", "fig_compare_x_overshoot.png",
                 "fig_compare_x_steady_error.png", "report.md"]:
        assert (tmp_path / name).stat().st_size > 0, name
    table = json.loads((tmp_path / "paper_simulation_metrics.json").read_text())
    arc = table["ARC (Table I)"]["events"][0]
    assert arc["max_drop"] == pytest.approx(0.1462, rel=0.01)
    assert (tmp_path / "fig4_paper_simulation_altitude.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    exp = json.loads((tmp_path / "experiment_metrics.json").read_text())
    assert set(exp) >= {"ARC", "PID"} and len(exp["ARC"]["events"]) == 2
    assert "ranking" in (tmp_path / "sensitivity.md").read_text()
    report = (tmp_path / "report.md").read_text()
    assert "## Motion-capture noise and latency" in report and "ARC, desired regressor" in report
    assert "## A verdict with error bars" in report and "x steady-state error" in report


def test_run_a_scenario_with_a_payload(tmp_path):
    assert cli.main(["run", "paper-simulation", "--payload", "0.2", "--out", str(tmp_path)]) == 0
    r = FlightResult.load(tmp_path / "paper-simulation")
    assert r.metrics["events"][0]["max_drop"] < 0.1462


@pytest.mark.parametrize("args", [["run", "no-such-scenario"], ["run", "paper-simulation", "--payload", "-1"],
                                  ["frobnicate"], []])
def test_bad_arguments_exit_non_zero_with_a_message(args, tmp_path):
    p = run(*args, *(["--out", str(tmp_path)] if args and args[0] == "run" else []))
    assert p.returncode != 0
    assert "error" in p.stderr.lower() or "usage" in p.stderr.lower()


def test_run_a_toml_file_with_another_controller_and_seed(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text('base = "paper-experiment"\nduration = 10.0\n')
    assert cli.main(["run", str(f), "--controller", "pid", "--seed", "5", "--out", str(tmp_path)]) == 0
    r = FlightResult.load(tmp_path / "paper-experiment-arc-as-pid.npz")
    assert r.info["controller"] == "pid"


def test_help_is_there():
    p = run("run", "--help")
    assert p.returncode == 0 and "TOML" in p.stdout
