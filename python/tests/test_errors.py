"""Every error kind: bad config (the CLI's message word for word, every problem listed),
unknown method (closest name), blow-up (IntegrationError with where and when), stability
refusal, panics (GranchainError, never a crash)."""

import subprocess
import sys

import pytest

import granchain
from granchain import ConfigError, GranchainError, IntegrationError

BAD = """
[chain]
kind = "alternating"
beads = 0
gamma = -1.0
radius = "big"

[integrator]
method = "velocity-verlet"
dt = 1e-8
"""


def _cli_message(p):
    assert p.returncode == 2, p.stderr
    assert p.stderr.startswith("error: ")
    return p.stderr[len("error: "):].rstrip("\n")


def test_load_error_is_the_cli_message_with_every_problem(tmp_path, cli):
    p = tmp_path / "bad.toml"
    p.write_text(BAD + "\n[observe]\nseries_bead = [1]\n")
    want = _cli_message(cli("run", p, check=False))
    with pytest.raises(ConfigError) as e:
        granchain.Config.load(p)
    assert str(e.value) == want
    assert isinstance(e.value, ValueError) and isinstance(e.value, GranchainError)
    assert "did you mean `observe.series_beads`" in str(e.value)
    assert e.value.problems and all(set(x) == {"key", "value", "allowed"} for x in e.value.problems)


def test_resolve_errors_are_listed_together_as_the_cli_does(tmp_path, cli):
    p = tmp_path / "bad.toml"
    p.write_text(BAD.replace('radius = "big"\n', ""))
    want = _cli_message(cli("run", p, check=False))
    cfg = granchain.Config.load(p)
    with pytest.raises(ConfigError) as e:
        granchain.run(cfg)
    assert str(e.value) == want
    # chain.beads and the stop bead it leaves out of range are both named: every problem
    # at once, one per line.
    assert "chain.beads" in want and "stop.peak_passed_bead" in want
    assert len(e.value.problems) >= 2
    with pytest.raises(ConfigError) as e2:
        cfg.check()
    assert str(e2.value) == want


def test_set_refuses_as_dash_dash_set(tmp_path, cli, small_path):
    cfg = granchain.Config.load(small_path)
    with pytest.raises(ConfigError) as e:
        cfg.set("chain.gama", 0.6)
    assert "did you mean `chain.gamma`" in str(e.value)
    with pytest.raises(ConfigError) as e:
        cfg.set("chain.beads", "many")
    # The same text as the command line's --set, whose message carries the file's path.
    want = _cli_message(cli("run", small_path, "--set", 'chain.beads="many"', check=False))
    assert want.endswith(str(e.value)), (want, str(e.value))
    cfg.set("chain.gamma", 0.6)
    assert cfg["chain.gamma"] == 0.6


def test_unknown_method_names_the_closest(small_path):
    cfg = granchain.Config.load(small_path)
    with pytest.raises(ValueError) as e:
        granchain.run(cfg, method="velocity-verlett")
    assert "did you mean `velocity-verlet`" in str(e.value)
    with pytest.raises(ValueError) as e:
        granchain.advise(cfg, tol=1e-3, methods=["rk5"])
    assert "unknown method" in str(e.value)


def test_blow_up_is_an_integration_error_with_time_bead_quantity(small_path, cli):
    # dt = 1e-4 s, above this chain's stability limit 4/omega_max = 8.1e-5 s: velocity
    # Verlet is unstable and the values explode; --force/force=True skips the a-priori refusal.
    want = cli("run", small_path, "--dt", "1e-4", "--force", "--out", small_path.parent / "x", check=False)
    assert want.returncode == 1
    with pytest.raises(IntegrationError) as e:
        granchain.run(granchain.Config.load(small_path), dt=1e-4, force=True)
    err = e.value
    assert str(err) == want.stderr[len("error: "):].rstrip("\n")
    assert isinstance(err, RuntimeError) and isinstance(err, GranchainError)
    assert err.kind in ("overlap", "non_finite", "energy_drift")
    assert err.time is not None and 0 < err.time < 1e-2
    assert err.quantity is not None
    if err.kind != "energy_drift":
        assert 1 <= err.bead <= 80
    assert not (small_path.parent / "x").exists()  # the CLI wrote nothing either


def test_energy_drift_has_no_bead(small_path):
    cfg = granchain.Config.load(small_path)
    cfg.set("observe.energy_error_limit", 1e-12)
    with pytest.raises(IntegrationError) as e:
        granchain.run(cfg)
    assert e.value.kind == "energy_drift" and e.value.quantity == "energy" and e.value.bead is None


def test_peak_never_arrived(small_path):
    # A threshold of 0.99 of the striker speed: a uniform chain's solitary wave carries about
    # 0.7 of it (Nesterenko), so no bead ever has a "leading peak" and the stop bead is
    # never passed.
    cfg = granchain.uniform(40, stop_bead=30, dt=1e-7, observe={"peak_threshold": 0.99})
    with pytest.raises(IntegrationError) as e:
        granchain.run(cfg)
    assert e.value.kind == "peak_never_arrived" and e.value.bead == 30 and e.value.time > 0


def test_unreachable_end_time_is_an_input_error():
    # No step can exceed about 1e154 s (its square overflows), so a run to 1e160 s could only
    # creep; the config refuses it, naming the key, the value and the bound.
    with pytest.raises(ConfigError) as e:
        granchain.run(granchain.uniform(20, method="dopri5", end_time=1e160))
    assert "stop.end_time = 1e160: must be <= 1e150" in str(e.value)
    assert [p["key"] for p in e.value.problems] == ["stop.end_time"]


def test_stability_refusal_is_an_input_error(small_path, cli):
    want = _cli_message(cli("run", small_path, "--dt", "1e-4", "--out", small_path.parent / "o", check=False))
    assert "stability limit" in want
    with pytest.raises(ConfigError) as e:
        granchain.run(granchain.Config.load(small_path), dt=1e-4)
    assert str(e.value) == want


def test_panics_become_granchain_errors():
    for on_worker in (True, False):
        with pytest.raises(GranchainError) as e:
            granchain._native._panic_for_test(on_worker)
        assert "internal error" in str(e.value)
    # ... and the module still works afterwards.
    assert granchain.methods()


def test_save_refuses_earlier_results(tmp_path, small_path):
    r = granchain.run(granchain.Config.load(small_path))
    r.save(tmp_path / "o")
    with pytest.raises(OSError):
        r.save(tmp_path / "o")
    assert r.save(tmp_path / "o", overwrite=True)
