"""The API's shape: the methods table, config reading and writing, chain builders, and the
suites (validate, study, reproduce) through the same library calls as the command line."""

import copy
import pickle

import numpy as np
import pytest

import granchain


def test_methods_are_the_cli_table(cli):
    table = cli("methods").stdout.splitlines()
    rows = [l.split() for l in table[1:] if l.strip()]
    ms = granchain.methods()
    assert [m["name"] for m in ms] == [r[0] for r in rows]
    yes = lambda b: "yes" if b else "-"
    for m, r in zip(ms, rows):
        assert str(m["order"]) == r[1]
        assert [yes(m[k]) for k in ("symplectic", "reversible", "adaptive", "implicit")] == r[2:6]
        assert (str(m["evals_per_step"]) if m["evals_per_step"] else "varies") == r[6]
        assert " ".join(r[7:]) == m["summary"]
        assert m["citation"]
    assert granchain.methods_table() == cli("methods").stdout


def test_default_is_the_paper_chain(repo):
    d = granchain.Config.default()
    paper = granchain.Config.load(repo / "validation" / "paper-chain.toml")
    # The file adds the series and snapshots of the paper's Figs. 2 and 3; the rest is the
    # declared defaults.
    for sec in ("chain", "initial", "integrator", "stop"):
        assert d.to_dict()[sec] == paper.to_dict()[sec], sec
    assert d["observe.series_beads"] == [] and paper["observe.series_beads"] == [31, 40, 51, 60]
    assert d["chain.kind"] == "alternating" and d["chain.gamma"] == 0.5 and d["chain.beads"] == 400
    assert d["integrator.atol"] is None
    with pytest.raises(KeyError, match="did you mean `chain.gamma`"):
        d["chain.gama"]
    assert "chain.gamma" in d and "chain.gama" not in d
    assert set(d.to_dict()) == {"chain", "initial", "integrator", "stop", "observe"}


def test_config_item_access_copy_pickle():
    c = granchain.Config.default()
    c["chain.gamma"] = 0.6
    c.set("observe.series_beads", np.array([3, 4]))
    c.set("initial.striker_velocity", np.float64(2.0))
    assert c["chain.gamma"] == 0.6 and c["observe.series_beads"] == [3, 4]
    assert c["initial.striker_velocity"] == 2.0
    d = copy.copy(c)
    d["chain.gamma"] = 0.7
    assert c["chain.gamma"] == 0.6
    e = pickle.loads(pickle.dumps(c))
    assert e == c and e.to_toml() == c.to_toml()
    c.set_text("chain.kind", "uniform")
    assert c["chain.kind"] == "uniform" and c["chain.gamma"] is None


def test_builders_write_the_configs_a_user_would():
    paper = granchain.Config.default()
    assert granchain.alternating(400, 0.5, stop_bead=200).to_toml() == paper.to_toml()
    u = granchain.uniform(50, radius=0.01, end_time=1e-4)
    assert u["chain.kind"] == "uniform" and u["stop.end_time"] == 1e-4 and u["stop.peak_passed_bead"] is None
    t = granchain.two_segment(100, 0.3, first_segment="heavy", interface=40)
    assert t["chain.first_segment"] == "heavy" and t["chain.interface"] == 40 and t["stop.peak_passed_bead"] == 50
    tp = granchain.tapered(30, 0.95)
    assert tp["chain.taper_ratio"] == 0.95
    m = 4.0 / 3.0 * np.pi * 0.01**3 * 7900.0
    ex = granchain.explicit(masses=[m, m, 2 * m, m], radii=[0.01, 0.01, 0.0126, 0.01], stop_bead=3, dt=1e-8)
    assert ex["chain.beads"] == 4 and ex["chain.masses"][2] == 2 * m
    for c in (u, t, tp, ex):
        c.check()
    r = granchain.run(ex)
    assert r.peaks.time[2] > 0
    with pytest.raises(granchain.ConfigError, match="chain.taper"):
        granchain.chains.from_dict({"chain": {"kind": "uniform", "taper": 0.9}})


def test_validate_one_case(tmp_path, repo):
    out = granchain.validate(
        case="two-body*",
        method="velocity-verlet",
        cases=repo / "validation" / "cases",
        references=repo / "validation" / "reference",
        reports=tmp_path,
    )
    assert out["rows"] and out["passed"], out["table"]
    assert {r["verdict"] for r in out["rows"]} == {"pass"}
    assert sorted(p.split("/")[-1] for p in out["written"]) == ["validation.json", "validation.md"]


def test_study_two_methods(tmp_path):
    cfg = granchain.alternating(40, 0.5, stop_bead=20, dt=1e-8)
    res = granchain.study(
        cfg, out=tmp_path / "s", methods=["velocity-verlet", "rk4"], max_points=4, ref_levels=4, ref_tol=1e-9, targets=[1e-4]
    )
    assert {r["method"] for r in res["rows"]} == {"velocity-verlet", "rk4"}
    assert res["winners"][0]["target"] == 1e-4
    assert "work_precision" in " ".join(res["written"])
    assert res["markdown"].startswith("#")


def test_reproduce_unknown_paper_is_an_input_error():
    with pytest.raises(granchain.ConfigError, match="huang2014"):
        granchain.reproduce("nobody2020")


def test_stub_lists_every_public_name():
    import ast
    import pathlib

    pkg = pathlib.Path(granchain.__file__).parent
    assert (pkg / "py.typed").exists()
    stub = ast.parse((pkg / "__init__.pyi").read_text())
    names = set()
    for node in stub.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, ast.ImportFrom):
            names.update(a.asname or a.name for a in node.names)
        elif isinstance(node, ast.AnnAssign):
            names.add(node.target.id)
    missing = set(granchain.__all__) - names
    assert not missing, missing
    for name in granchain.__all__:
        obj = getattr(granchain, name)
        if callable(obj) and not isinstance(obj, type(granchain)):
            assert obj.__doc__, f"{name} has no docstring"
