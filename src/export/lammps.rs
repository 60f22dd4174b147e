//! A LAMMPS input for the chain of a granchain config.
//!
//! The settings that make LAMMPS compute granchain's model (docs/verifying-dem-codes.md):
//! SI units; spheres on the x axis exactly touching (or overlapping by the static overlap of
//! the precompression); per-atom diameter and density, so each atom's mass is granchain's;
//! `pair_style granular` with `hertz/material E 0 nu` (no normal damping) and a tangential
//! model with zero stiffness and friction, whose normal force for identical materials is
//! `(4/3) E/(2(1-nu^2)) sqrt(R_eff) delta^{3/2}`, granchain's `k_n delta^{3/2}`; `fix
//! nve/sphere`, which is velocity Verlet; and a sorted dump with 17 significant digits.
//! A linear contact (`chain.contact_exponent = 1`) is exported as `hooke k 0`.

use super::{refuse_common, AtomTypes, ExportError, ExportOptions, Exported};
use crate::config::Config;
use std::fmt::Write as _;
use std::path::Path;

/// The engine's name in messages.
pub const ENGINE: &str = "LAMMPS";

fn num(x: f64) -> String {
    format!("{x:?}")
}

/// The input text for `config`, and how long it runs. The end time is that of the granchain
/// run of the same config (its stop rule: the pulse passing `stop.peak_passed_bead` or
/// `stop.end_time`), rounded up to a whole number of dump intervals.
pub fn input(config: &Config, source: &str, opts: &ExportOptions) -> Result<Exported, ExportError> {
    refuse_common(config, ENGINE)?;
    let n_exp = config.chain.contact_exponent;
    if n_exp != 1.5 && n_exp != 1.0 {
        return Err(ExportError::Unsupported {
            engine: ENGINE,
            key: "chain.contact_exponent".into(),
            value: num(n_exp),
            why: "pair granular has the Hertz law (3/2, hertz/material) and the linear law (1, \
                  hooke) but no general power law"
                .into(),
        });
    }
    if opts.dump_every == 0 {
        return Err(ExportError::Option {
            key: "dump_every",
            value: "0".into(),
            allowed: "a dump interval of at least 1 step".into(),
        });
    }
    let resolved = config.resolve()?;
    let out = crate::run::simulate(&resolved, None)?;
    let chain = &resolved.chain;
    let dt = config.integrator.dt;
    let n = chain.len();
    let k_dump = opts.dump_every;
    let steps_needed = (out.final_state.t / dt).ceil() as u64;
    let steps = steps_needed.div_ceil(k_dump).max(1) * k_dump;
    let t_end = steps as f64 * dt;

    // Centres: bead 1 at the origin, each next one R_i + R_{i+1} minus the static overlap on.
    let mut x = vec![0.0; n];
    for i in 1..n {
        x[i] = x[i - 1] + chain.radius[i - 1] + chain.radius[i] - chain.rest_overlap[i - 1];
    }
    let r_max = chain.radius.iter().cloned().fold(0.0, f64::max);
    let v_max = resolved
        .velocities
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    // Room for the ends to move: far more than the beads travel in the run.
    let margin = 4.0 * r_max + 10.0 * v_max * t_end + 0.05 * x[n - 1];

    let types: Vec<usize> = match opts.atom_types {
        AtomTypes::One => vec![1; n],
        AtomTypes::ByMass | AtomTypes::ByMassDiagonalOnly => {
            let mut seen: Vec<f64> = Vec::new();
            chain
                .mass
                .iter()
                .map(|m| match seen.iter().position(|s| s == m) {
                    Some(i) => i + 1,
                    None => {
                        seen.push(*m);
                        seen.len()
                    }
                })
                .collect()
        }
    };
    let n_types = types.iter().copied().max().unwrap_or(1);
    let c = &config.chain;

    let mut s = String::new();
    let w = &mut s;
    let _ = writeln!(
        w,
        "# LAMMPS input written by `granchain export lammps` from {source}."
    );
    let _ = writeln!(
        w,
        "# It computes granchain's model: {n} elastic spheres on the x axis, Hertz contacts \
         without damping or\n# tangential force, velocity Verlet with dt = {}. Check a run with\n#   \
         lmp -in {} && granchain verify lammps {} --input {}",
        num(dt),
        super::INPUT_FILE,
        opts.dump_file,
        super::INPUT_FILE
    );
    let _ = writeln!(w, "# Every setting below says why it is there; change the chain in the granchain config and\n# export again rather than editing the atom lines by hand.\n");
    let _ = writeln!(
        w,
        "# SI units: verify reads metres, kilograms, seconds, newtons."
    );
    let _ = writeln!(w, "units           si");
    let _ = writeln!(w, "# Spheres carry their own diameter and density, so each mass is rho (4/3) pi R^3 as in granchain.");
    let _ = writeln!(w, "atom_style      sphere");
    let _ = writeln!(w, "dimension       3");
    let _ = writeln!(
        w,
        "# Fixed, non-periodic box: the ends of the chain are free, as in granchain without walls."
    );
    let _ = writeln!(w, "boundary        f f f");
    let _ = writeln!(w, "atom_modify     map array");
    let _ = writeln!(w, "# Granular pair styles need the neighbours' velocities.");
    let _ = writeln!(w, "comm_modify     vel yes");
    let _ = writeln!(
        w,
        "region          box block {} {} {} {} {} {} units box",
        num(-margin),
        num(x[n - 1] + margin),
        num(-2.0 * r_max),
        num(2.0 * r_max),
        num(-2.0 * r_max),
        num(2.0 * r_max)
    );
    let _ = writeln!(w, "create_box      {n_types} box");
    let _ = writeln!(
        w,
        "\n# The beads, in chain order along x (atom id = bead number). Neighbours touch exactly{}.",
        if c.precompression > 0.0 {
            format!(
                ", less the static\n# overlap (F0/k)^(2/3) of the precompression F0 = {} N",
                num(c.precompression)
            )
        } else {
            String::new()
        }
    );
    for i in 0..n {
        let _ = writeln!(
            w,
            "create_atoms    {} single {} 0.0 0.0 units box",
            types[i],
            num(x[i])
        );
    }
    let _ = writeln!(
        w,
        "\n# Diameter and density of every bead (density = mass / ((4/3) pi R^3))."
    );
    let uniform_r = chain.radius.iter().all(|&r| r == chain.radius[0]);
    if uniform_r {
        let _ = writeln!(
            w,
            "set             atom * diameter {}",
            num(2.0 * chain.radius[0])
        );
    }
    for i in 0..n {
        if !uniform_r {
            let _ = writeln!(
                w,
                "set             atom {} diameter {}",
                i + 1,
                num(2.0 * chain.radius[i])
            );
        }
        let r = chain.radius[i];
        let rho = chain.mass[i] / (4.0 / 3.0 * std::f64::consts::PI * r * r * r);
        let _ = writeln!(w, "set             atom {} density {}", i + 1, num(rho));
    }
    let _ = writeln!(w, "\n# Initial velocities (all others at rest).");
    for (i, &v) in resolved.velocities.iter().enumerate() {
        if v != 0.0 {
            let _ = writeln!(w, "set             atom {} vx {}", i + 1, num(v));
        }
    }

    let law = |_: usize| -> String {
        if n_exp == 1.5 {
            // pair granular mixes per type; one material throughout, so E and nu are the same.
            format!(
                "hertz/material {} 0.0 {} tangential linear_nohistory 0.0 0.0",
                num(c.youngs_modulus),
                num(c.poisson_ratio)
            )
        } else {
            format!(
                "hooke {} 0.0 tangential linear_nohistory 0.0 0.0",
                num(chain.stiffness[0])
            )
        }
    };
    if n_exp == 1.0 && chain.stiffness.iter().any(|&k| k != chain.stiffness[0]) {
        return Err(ExportError::Unsupported {
            engine: ENGINE,
            key: "chain.contact_exponent".into(),
            value: "1".into(),
            why: "a linear contact is exported with one spring constant (hooke k), and this \
                  chain's contacts have several (different radii)"
                .into(),
        });
    }
    let _ = writeln!(
        w,
        "\n# The contact law. pair granular with hertz/material E 0 nu: normal force"
    );
    let _ = writeln!(w, "# (4/3) E/(2(1-nu^2)) sqrt(R_eff) delta^(3/2) for identical materials = granchain's k_n delta^(3/2);");
    let _ = writeln!(w, "# normal damping 0 (granchain's chain is elastic); tangential stiffness and friction 0 (a 1-D");
    let _ = writeln!(
        w,
        "# chain has no tangential motion, and a zero tangential model keeps it so)."
    );
    let _ = writeln!(w, "pair_style      granular");
    match opts.atom_types {
        AtomTypes::One => {
            let _ = writeln!(w, "pair_coeff      * * {}", law(0));
        }
        AtomTypes::ByMass => {
            let _ = writeln!(
                w,
                "# Several atom types: every pair of types is given its law explicitly, so no"
            );
            let _ = writeln!(w, "# contact is left to the engine's mixing or defaults.");
            for i in 1..=n_types {
                for j in i..=n_types {
                    let _ = writeln!(w, "pair_coeff      {i} {j} {}", law(0));
                }
            }
        }
        AtomTypes::ByMassDiagonalOnly => {
            let _ = writeln!(
                w,
                "# DELIBERATELY INCOMPLETE: only the diagonal pairs are given, the setup that some"
            );
            let _ = writeln!(w, "# LAMMPS versions silently run with unlike contacts that are not Hertz. Written to");
            let _ = writeln!(
                w,
                "# check the engine; for real work give `pair_coeff * *` or every pair I J."
            );
            for i in 1..=n_types {
                let _ = writeln!(w, "pair_coeff      {i} {i} {}", law(0));
            }
        }
    }
    let _ = writeln!(
        w,
        "# The neighbour skin only decides when lists are rebuilt; contacts are exact either way."
    );
    let _ = writeln!(w, "neighbor        {} bin", num(0.2 * r_max));
    let _ = writeln!(w, "neigh_modify    every 1 delay 0 check yes");
    let _ = writeln!(
        w,
        "\n# fix nve/sphere is velocity Verlet (kick-drift-kick), granchain's velocity-verlet."
    );
    let _ = writeln!(w, "fix             integrate all nve/sphere");
    if c.precompression > 0.0 {
        let _ = writeln!(
            w,
            "\n# Precompression: constant forces F0 on the end beads hold the static overlaps."
        );
        let _ = writeln!(w, "group           first id 1");
        let _ = writeln!(w, "group           last id {n}");
        let _ = writeln!(
            w,
            "fix             push_first first addforce {} 0.0 0.0",
            num(c.precompression)
        );
        let _ = writeln!(
            w,
            "fix             push_last last addforce {} 0.0 0.0",
            num(-c.precompression)
        );
    }
    let _ = writeln!(w, "timestep        {}", num(dt));
    let _ = writeln!(
        w,
        "\n# The output granchain verify reads: every atom's id, type, mass, radius, x, vx and fx,"
    );
    let _ = writeln!(
        w,
        "# sorted by id, at full precision, with the units and the time in every frame."
    );
    let _ = writeln!(
        w,
        "dump            chain all custom {k_dump} {} id type mass radius x vx fx",
        opts.dump_file
    );
    let _ = writeln!(
        w,
        "dump_modify     chain sort id format float %.17g units yes time yes"
    );
    let _ = writeln!(w, "thermo          {}", (steps / 10).max(1));
    let _ = writeln!(
        w,
        "# {steps} steps: t_end = {} s, when granchain's run of this config stopped.",
        num(t_end)
    );
    let _ = writeln!(w, "run             {steps}");
    Ok(Exported {
        input: s,
        steps,
        dt,
        dump_every: k_dump,
    })
}

/// Write [`input`] as `dir/in.granchain`; returns the path.
pub fn write(
    config: &Config,
    source: &str,
    opts: &ExportOptions,
    dir: &Path,
) -> Result<(std::path::PathBuf, Exported), ExportError> {
    let e = input(config, source, opts)?;
    let io = |p: &Path, err: std::io::Error| ExportError::Io {
        path: p.to_path_buf(),
        message: err.to_string(),
    };
    std::fs::create_dir_all(dir).map_err(|err| io(dir, err))?;
    let path = dir.join(super::INPUT_FILE);
    crate::output::write_atomic(&path, e.input.as_bytes()).map_err(|err| io(&path, err))?;
    Ok((path, e))
}
