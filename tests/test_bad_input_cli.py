"""Bad input at quadarc.cli.main (argv); the contract and its argparse exception are in
tests/bad_input.py."""

import contextlib
import io

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bad_input import FEW, junk, outcome, raises_naming
from quadarc import cli


def run_cli(argv):
    """main(argv) with stdout and stderr captured: (return code, TypeError/ValueError, stderr);
    argparse's SystemExit propagates."""
    err = io.StringIO()

    def main():
        try:
            return cli.main(argv)
        except SystemExit as e:
            return ("exit", e.code)

    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code, exc = outcome(main)
    if isinstance(code, tuple):
        raise SystemExit(code[1])
    return code, exc, err.getvalue()


def cli_argv(out):
    value = st.sampled_from(["nan", "-1", "0.2", "x", "", "1e400", "--", "-", "5", "paper-simulation"])
    run = st.tuples(st.sampled_from(["paper-simulation", "paper-simulation-no-adaptation", "nope", "", "x.toml", "-x", "nan"]),
                    st.lists(st.tuples(st.sampled_from(["--payload", "--controller", "--seed", "--out", "--bogus"]), value),
                             max_size=2)).map(lambda t: ["run", t[0], *[a for kv in t[1] for a in kv], "--out", out])
    # The slow commands only with a malformed option (argparse refuses it before any work).
    slow = st.sampled_from([["reproduce", "--bogus"], ["tune", "--out"], ["faults", "--seed", "x"], ["reproduce", "extra"]])
    other = st.lists(st.sampled_from(["list", "frobnicate", "", "-h", "--payload", "run", "nope"]), max_size=3)
    # Not None: main(None) would parse pytest's own command line.
    return st.one_of(run, slow, other, junk.filter(lambda v: v is not None), st.just("run"),
                     st.lists(st.integers(), min_size=1, max_size=2))


@settings(max_examples=FEW, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_cli_main(data, tmp_path_factory):
    out = str(tmp_path_factory.mktemp("cli"))
    argv = data.draw(cli_argv(out))
    try:
        code, exc, err = run_cli(argv)
    except SystemExit as e:  # argparse: usage or help
        assert e.code in (0, 2)
        return
    if exc is not None:
        assert isinstance(exc, TypeError) and "argv" in str(exc)
    elif code != 0:
        assert code == 2 and "quadarc: error:" in err


def test_cli_bad_values_name_them(tmp_path):
    code, exc, err = run_cli(["run", "no-such-scenario", "--out", str(tmp_path)])
    assert code == 2 and "no-such-scenario" in err
    code, exc, err = run_cli(["run", "paper-simulation", "--payload", "nan", "--out", str(tmp_path)])
    assert code == 2 and "mass" in err
    f = tmp_path / "bad.toml"
    f.write_text('duration = 1.0\nwibble = 3\n')
    code, exc, err = run_cli(["run", str(f), "--out", str(tmp_path)])
    assert code == 2 and "wibble" in err and str(f) in err
    with pytest.raises(SystemExit) as info:
        run_cli(["run"])
    assert info.value.code == 2
    raises_naming(TypeError, cli.main, "run", names="argv")
