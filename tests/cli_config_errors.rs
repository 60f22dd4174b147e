//! Bad configurations: each must be rejected with a message naming the key, the value and what
//! is allowed. The table is the contract: a change of wording is a deliberate edit here.

use granchain::config::Config;

/// (what, config text, the exact message)
const CASES: &[(&str, &str, &str)] = &[
    ("negative gamma", "[chain]\ngamma = -0.5\n", "chain.gamma = -0.5: must be finite and > 0 (mass ratio m_light/m_heavy)"),
    ("zero gamma", "[chain]\ngamma = 0.0\n", "chain.gamma = 0.0: must be finite and > 0 (mass ratio m_light/m_heavy)"),
    ("NaN gamma", "[chain]\ngamma = nan\n", "chain.gamma = NaN: must be finite and > 0 (mass ratio m_light/m_heavy)"),
    ("one bead", "[chain]\nbeads = 1\n[stop]\npeak_passed_bead = 1\n", "chain.beads = 1: a chain needs at least 2 beads"),
    ("zero radius", "[chain]\nradius = 0.0\n", "chain.radius = 0.0: must be finite and > 0 (m)"),
    ("negative density", "[chain]\ndensity = -7900.0\n", "chain.density = -7900.0: must be finite and > 0 (kg/m^3)"),
    ("infinite E", "[chain]\nyoungs_modulus = inf\n", "chain.youngs_modulus = inf: must be finite and > 0 (Pa)"),
    ("nu = 0.5", "[chain]\npoisson_ratio = 0.5\n", "chain.poisson_ratio = 0.5: must lie in (-1, 0.5)"),
    ("nu = -1", "[chain]\npoisson_ratio = -1.0\n", "chain.poisson_ratio = -1: must lie in (-1, 0.5)"),
    ("exponent below 1", "[chain]\ncontact_exponent = 0.5\n", "chain.contact_exponent = 0.5: must be finite and >= 1 (3/2 is Hertz)"),
    ("negative precompression", "[chain]\nprecompression = -1.0\n", "chain.precompression = -1: must be finite and >= 0 (static force, N)"),
    ("unknown chain kind", "[chain]\nkind = \"alternate\"\n", "chain.kind = \"alternate\": unknown chain kind; did you mean `alternating`? valid: uniform, alternating, two-segment, tapered, explicit"),
    ("tapered without ratio", "[chain]\nkind = \"tapered\"\n", "chain.taper_ratio = (missing): required for chain.kind = \"tapered\" (> 0)"),
    ("per-bead list on a non-explicit chain", "[chain]\nmasses = [1.0, 2.0]\n", "chain.masses = (list): per-bead lists need chain.kind = \"explicit\" (kind is \"alternating\")"),
    ("negative explicit mass", "[chain]\nkind = \"explicit\"\nmasses = [1.0, -2.0]\n[stop]\npeak_passed_bead = 2\n", "chain.masses[2] = -2.0: must be finite and > 0 (kg)"),
    ("zero dt", "[integrator]\ndt = 0.0\n", "integrator.dt = 0.0: must be finite and > 0 (s)"),
    ("negative dt", "[integrator]\ndt = -1e-8\n", "integrator.dt = -1e-8: must be finite and > 0 (s)"),
    ("misspelt method", "[integrator]\nmethod = \"velocity-verlit\"\n", "integrator.method = \"velocity-verlit\": unknown method; did you mean `velocity-verlet`? valid: "),
    ("rtol above 1", "[integrator]\nrtol = 2.0\n", "integrator.rtol = 2: must lie in (0, 1)"),
    ("stop bead beyond the chain", "[stop]\npeak_passed_bead = 401\n", "stop.peak_passed_bead = 401: beads are numbered 1..=400"),
    ("stop bead 0", "[stop]\npeak_passed_bead = 0\n", "stop.peak_passed_bead = 0: beads are numbered 1..=400"),
    ("negative end time", "[stop]\nend_time = -1.0\n", "stop.end_time = -1.0: must be finite and > 0 (s)"),
    ("snapshot bead beyond the chain", "[observe]\nsnapshot_beads = [31, 500]\n", "observe.snapshot_beads = 500: beads are numbered 1..=400"),
    ("series without interval", "[observe]\nseries_beads = [31]\n", "observe.series_interval = (missing): required with observe.series_beads (s, > 0)"),
    ("contact beyond the chain", "[observe]\ncontacts = [400]\n", "observe.contacts = 400: contact j joins beads j and j+1: must be in 1..=399"),
    ("zero striker", "[initial]\nstriker_velocity = 0.0\n", "initial.striker_velocity = 0: must be finite and non-zero (m/s)"),
    ("velocity list of the wrong length", "[initial]\nvelocities = [1.0, 0.0]\n", "initial.velocities = 2 values: one per bead (400), m/s"),
    ("unknown key", "[chain]\ngama = 0.5\n", "chain.gama = 0.5: unknown key; did you mean `chain.gamma`? valid keys of [chain]: "),
    ("unknown section", "[chian]\ngamma = 0.5\n", "[chian] = (section): unknown section; did you mean [chain]? valid: chain, initial, integrator, stop, observe"),
    // Value types, sizes and the remaining keys.
    ("string where an integer belongs", "[chain]\nbeads = \"many\"\n", "chain.beads = \"many\": invalid type: string \"many\", expected usize (line 2, column 9); allowed: an integer >= 2 (number of beads)"),
    ("integer where a boolean belongs", "[chain]\nright_wall = 3\n", "chain.right_wall = 3: invalid type: integer `3`, expected a boolean (line 2, column 14); allowed: true or false"),
    ("unknown segment name", "[chain]\nkind = \"two-segment\"\nfirst_segment = \"middle\"\n", "chain.first_segment = \"middle\": unknown variant `middle`, expected `light` or `heavy` (line 3, column 17); allowed: \"light\" or \"heavy\""),
    ("float in a bead list", "[observe]\ncontacts = [1.5]\n", "observe.contacts = [1.5]: invalid type: floating point `1.5`, expected usize (line 2, column 12); allowed: a list of integers in 1..N-1 (contact j joins beads j, j+1)"),
    ("a key that is not a section", "chain = 3\n", "chain = 3: must be a [section] of keys"),
    ("absurd bead count", "[chain]\nbeads = 1000000000000\n", "chain.beads = 1000000000000: at most 200000000 beads (a run holds ~200 bytes per bead)"),
    ("precompression beyond the overlap limit", "[chain]\nprecompression = 1e12\n", "chain.precompression = 1000000000000.0: the static overlap at contact 1-2 is 6.350e2 of the bead radius, beyond observe.overlap_limit = 0.1 (Hertz contact needs small strain); at most about 1.976e6 N"),
    ("series interval too short to hold", "[observe]\nseries_beads = [3]\nseries_interval = 1e-20\n", "observe.series_interval = 1e-20: would record 1.530e19 samples by t = 1.530e-1 s; at most 1e8, so the interval must be >= 1.530e-9 s"),
    ("zero series interval", "[observe]\nseries_beads = [3]\nseries_interval = 0.0\n", "observe.series_interval = 0.0: must be finite and > 0 (s)"),
    ("negative taper ratio", "[chain]\nkind = \"tapered\"\ntaper_ratio = -0.9\n", "chain.taper_ratio = -0.9: must be finite and > 0 (radius of bead i+1 / bead i)"),
    ("interface outside the chain", "[chain]\nkind = \"two-segment\"\ninterface = 400\n", "chain.interface = 400: beads in the first segment: 1..=399"),
    ("explicit radii of the wrong length", "[chain]\nkind = \"explicit\"\nmasses = [1.0, 1.0, 1.0]\nradii = [0.01, 0.01]\n[stop]\npeak_passed_bead = 3\n", "chain.radii = 2 values: one per bead (3), m"),
    ("explicit Poisson ratio out of range", "[chain]\nkind = \"explicit\"\nradii = [0.01, 0.01]\npoisson_ratios = [0.3, 0.7]\n[stop]\npeak_passed_bead = 2\n", "chain.poisson_ratios[2] = 0.7: must lie in (-1, 0.5)"),
    ("NaN dt", "[integrator]\ndt = nan\n", "integrator.dt = NaN: must be finite and > 0 (s)"),
    ("negative atol", "[integrator]\natol = -1e-9\n", "integrator.atol = -1e-9: must be finite and > 0 (m)"),
    ("zero rtol", "[integrator]\nrtol = 0.0\n", "integrator.rtol = 0: must lie in (0, 1)"),
    ("peak threshold above 1", "[observe]\npeak_threshold = 1.5\n", "observe.peak_threshold = 1.5: must lie in (0, 1) (fraction of the largest initial speed)"),
    ("zero invariant interval", "[observe]\ninvariants_every = 0\n", "observe.invariants_every = 0: must be >= 1 (steps)"),
    ("zero overlap limit", "[observe]\noverlap_limit = 0.0\n", "observe.overlap_limit = 0.0: must be finite and > 0 (fraction of the radius)"),
    ("negative energy limit", "[observe]\nenergy_error_limit = -1.0\n", "observe.energy_error_limit = -1.0: must be finite and > 0 (relative)"),
    ("negative snapshot time", "[observe]\nsnapshot_times = [-1e-3]\n", "observe.snapshot_times = -0.001: must be finite and >= 0 (s)"),
    ("series bead 0", "[observe]\nseries_beads = [0]\nseries_interval = 1e-6\n", "observe.series_beads = 0: beads are numbered 1..=400"),
    ("all velocities zero", "[chain]\nbeads = 2\n[initial]\nvelocities = [0.0, 0.0]\n[stop]\npeak_passed_bead = 2\n", "initial.velocities = all zero: at least one bead must move (m/s)"),
    ("infinite velocity", "[chain]\nbeads = 2\n[initial]\nvelocities = [inf, 0.0]\n[stop]\npeak_passed_bead = 2\n", "initial.velocities[1] = inf: must be finite (m/s)"),
    ("infinite end time", "[stop]\nend_time = inf\n", "stop.end_time = inf: must be finite and > 0 (s)"),
    ("striker beyond small strain", "[initial]\nstriker_velocity = 1000.0\n", "initial.striker_velocity = 1000.0: the collision of bead 1 with bead 2 alone (two free beads; the chain only resists more) overlaps 4.527e-1 of the bead radius, beyond observe.overlap_limit = 0.1 (Hertz contact needs small strain); at most about 1.514e2 m/s for these beads and this material"),
    ("end time beyond any run", "[stop]\nend_time = 1e160\n", "stop.end_time = 1e160: must be <= 1e150 (s; a step of more than about 1e154 s overflows its square)"),
    ("unknown key with no close match", "[integrator]\nsolver = \"bdf\"\n", "integrator.solver = \"bdf\": unknown key; valid keys of [integrator]: method, dt, rtol, atol"),
    // Chain kinds: a key the kind does not use is refused, naming the kind and what it uses.
    ("gamma on a uniform chain", "[chain]\nkind = \"uniform\"\ngamma = 0.6\n", "chain.gamma = 0.6: not used by kind = \"uniform\" (only by alternating, two-segment); kind = \"uniform\" uses kind, beads, radius, density, youngs_modulus, poisson_ratio, contact_exponent, precompression, left_wall, right_wall"),
    ("taper ratio on the paper chain", "[chain]\ntaper_ratio = 0.9\n", "chain.taper_ratio = 0.9: not used by kind = \"alternating\" (only by tapered); kind = \"alternating\" uses kind, beads, gamma, radius, density, youngs_modulus, poisson_ratio, contact_exponent, precompression, left_wall, right_wall"),
    ("segment order on a tapered chain", "[chain]\nkind = \"tapered\"\ntaper_ratio = 0.9\nfirst_segment = \"heavy\"\n", "chain.first_segment = \"heavy\": not used by kind = \"tapered\" (only by two-segment); kind = \"tapered\" uses kind, beads, radius, density, youngs_modulus, poisson_ratio, contact_exponent, precompression, left_wall, right_wall, taper_ratio"),
    ("wrong type for the kind", "[chain]\nkind = 3\n", "chain.kind = 3: invalid type: integer `3`, expected a string (line 2, column 8); allowed: a string: uniform, alternating, two-segment, tapered or explicit"),
];

fn message(text: &str) -> String {
    match Config::from_toml(text, &[], "case.toml") {
        Err(e) => e.to_string(),
        Ok(c) => match c.resolve() {
            Err(e) => format!("case.toml: {e}"),
            Ok(_) => "accepted".into(),
        },
    }
}

#[test]
fn every_bad_config_is_rejected_with_its_message() {
    assert!(CASES.len() >= 25);
    let mut failures = Vec::new();
    for (what, text, want) in CASES {
        let got = message(text);
        let want = format!("case.toml: {want}");
        // Messages that list every valid name end with ": "; the list grows with the registry.
        let ok = if want.ends_with(": ") {
            got.starts_with(&want)
        } else {
            got == want
        };
        if !ok {
            failures.push(format!("{what}:\n  want {want}\n  got  {got}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// TOML syntax and type errors carry line and column.
#[test]
fn syntax_errors_name_line_and_column() {
    let m = message("[chain]\ngamma = \n");
    assert!(
        m.starts_with("case.toml: TOML parse error at line 2, column 9"),
        "{m}"
    );
    let m = message("[chain]\nbeads = \"many\"\n");
    assert!(
        m.contains("line 2, column 9") && m.contains("expected usize"),
        "{m}"
    );
}

/// All problems are reported at once, not only the first.
#[test]
fn every_problem_is_reported_together() {
    let m = message("[chain]\ngamma = -1.0\nradius = 0.0\n[integrator]\ndt = 0.0\n");
    for key in ["chain.gamma", "chain.radius", "integrator.dt"] {
        assert!(m.contains(key), "{key} missing from: {m}");
    }
}

/// `--set` overrides reach every key, and a bad override is named like a bad file value.
#[test]
fn set_overrides_apply_and_are_checked() {
    let c = Config::from_toml(
        "",
        &[
            "chain.gamma=0.6".into(),
            "integrator.method=\"velocity-verlet\"".into(),
        ],
        "x",
    )
    .unwrap();
    assert_eq!(c.chain.gamma(), Some(0.6));
    let e = Config::from_toml("", &["chain.gamma".into()], "x")
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "x: --set = \"chain.gamma\": expected KEY=VALUE, e.g. chain.gamma=0.6"
    );
    let e = Config::from_toml("", &["chain.gamm=0.6".into()], "x")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("x: chain.gamm = 0.6: unknown key; did you mean `chain.gamma`?"),
        "{e}"
    );
}

/// `[stop]` absent: the paper's stop at bead 200; `[stop]` with only `end_time`: that alone.
#[test]
fn stop_section_defaults() {
    let c = Config::from_toml("", &[], "x").unwrap();
    assert_eq!(
        (c.stop.end_time, c.stop.peak_passed_bead),
        (None, Some(200))
    );
    let c = Config::from_toml("[chain]\nbeads = 8\n[stop]\nend_time = 1e-3\n", &[], "x").unwrap();
    assert_eq!(
        (c.stop.end_time, c.stop.peak_passed_bead),
        (Some(1e-3), None)
    );
    assert!(
        c.resolve().is_ok(),
        "an 8-bead chain with an end time needs no bead stop"
    );
    let c = Config::from_toml("", &["stop.end_time=1e-3".into()], "x").unwrap();
    assert_eq!(
        c.stop.peak_passed_bead, None,
        "--set stop.end_time creates [stop] too"
    );
}

/// The documented defaults are the ones `Default` sets, and the shipped example file is
/// exactly the default config (so the README's "paper chain" is what runs).
#[test]
fn paper_chain_file_is_the_default() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/validation/paper-chain.toml"
    ))
    .unwrap();
    let c = Config::from_toml(&text, &[], "paper-chain.toml").unwrap();
    let mut d = Config::default();
    d.observe.snapshot_beads = vec![31, 40, 51, 60];
    d.observe.series_beads = vec![31, 40, 51, 60];
    d.observe.series_interval = Some(1e-6);
    assert_eq!(c, d);
    assert_eq!(
        (
            d.chain.beads,
            d.chain.gamma(),
            d.integrator.dt,
            d.stop.peak_passed_bead
        ),
        (400, Some(0.5), 1e-8, Some(200))
    );
    assert_eq!(d.integrator.method, "velocity-verlet");
}

/// `Config::set` is the `--set` path: the same values, refusals and messages, and a key the
/// chain kind does not use is refused whether the kind comes from the file or from `--set`.
#[test]
fn set_is_the_override_path() {
    let mut c = Config::default();
    c.set("chain.gamma", "0.6").unwrap();
    c.set("integrator.method", "rk4").unwrap();
    let o = Config::from_toml(
        "",
        &["chain.gamma=0.6".into(), "integrator.method=rk4".into()],
        "x",
    )
    .unwrap();
    assert_eq!(c, o);
    let e = Config::default()
        .set("chain.beads", "-3")
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "chain.beads = -3: invalid value: integer `-3`, expected usize (from --set); allowed: an integer >= 2 (number of beads)"
    );
    let e = Config::default()
        .set("chain.gamm", "0.6")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("chain.gamm = 0.6: unknown key; did you mean `chain.gamma`?"),
        "{e}"
    );
    // The kind from --set judges the file's keys, and the kind from the file judges --set's.
    let e = Config::from_toml(
        "[chain]\ngamma = 0.6\n",
        &["chain.kind=uniform".into()],
        "x",
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.starts_with("x: chain.gamma = 0.6: not used by kind = \"uniform\""),
        "{e}"
    );
    let e = Config::from_toml(
        "[chain]\nkind = \"uniform\"\n",
        &["chain.gamma=0.6".into()],
        "x",
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.starts_with("x: chain.gamma = 0.6: not used by kind = \"uniform\""),
        "{e}"
    );
    // Switching kind by --set keeps the file's keys of the new kind.
    let c = Config::from_toml(
        "[chain]\ngamma = 0.3\n",
        &["chain.kind=two-segment".into()],
        "x",
    )
    .unwrap();
    assert_eq!(c.chain.gamma(), Some(0.3));
    let mut t = Config::default();
    t.set_value("chain.kind", "tapered").unwrap();
    t.set_value("chain.taper_ratio", 0.9).unwrap();
    assert!(t.resolve().is_ok());
}
