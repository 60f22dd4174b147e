//! Finding the SLURM cluster of the integration tests on a real cluster
//! (tests/workflow_slurm.rs, tests/workflow_locate_slurm.rs): `.ci/run` starts one with
//! `.ci/slurm-up.sh` and exports `SLURM_CONF`. With `CI` or `GRANCHAIN_REQUIRE_SLURM` set, a
//! missing cluster (or, for the tests that need it, missing accounting) is a failure;
//! otherwise the test is skipped with a message.

use std::process::Command;

fn output_text(o: &std::process::Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// `Err(why)` when no cluster answers.
pub fn cluster() -> Result<(), String> {
    let o = Command::new("sinfo")
        .args(["-h", "-o", "%a %D"])
        .output()
        .map_err(|e| format!("`sinfo` not found ({e})"))?;
    let t = output_text(&o);
    if !o.status.success() || !t.contains("up") {
        return Err(format!(
            "`sinfo` finds no partition that is up: {}",
            t.trim()
        ));
    }
    Ok(())
}

/// `Err(why)` when `sacct` does not answer (accounting off, or slurmdbd down).
pub fn accounting() -> Result<(), String> {
    let o = Command::new("sacct")
        .args(["-n", "-X", "-P", "-o", "JobID", "-S", "now"])
        .output()
        .map_err(|e| format!("`sacct` not found ({e})"))?;
    if !o.status.success() {
        return Err(format!(
            "`sacct` does not answer (is accounting on?): {}",
            output_text(&o).trim()
        ));
    }
    Ok(())
}

fn required() -> bool {
    std::env::var_os("CI").is_some() || std::env::var_os("GRANCHAIN_REQUIRE_SLURM").is_some()
}

fn skip_or_fail(name: &str, why: &str) -> bool {
    assert!(
        !required(),
        "SLURM is required here (CI or GRANCHAIN_REQUIRE_SLURM is set) but {why}; \
         .ci/run starts a cluster (with accounting) with .ci/slurm-up.sh"
    );
    eprintln!(
        "SKIPPED {name}: {why}. To run it: \
         sudo .ci/slurm-up.sh && export SLURM_CONF=/tmp/granchain-slurm/slurm.conf \
         (stop with .ci/slurm-down.sh)"
    );
    false
}

/// Whether to run test `name`: a cluster answers (true), or none does and neither `CI` nor
/// `GRANCHAIN_REQUIRE_SLURM` is set (false, the test says it is skipped); else it fails.
pub fn have_cluster(name: &str) -> bool {
    match cluster() {
        Ok(()) => true,
        Err(why) => skip_or_fail(name, &why),
    }
}

/// As [`have_cluster`], and `sacct` answers too (`.ci/slurm-up.sh` starts slurmdbd).
pub fn have_cluster_with_accounting(name: &str) -> bool {
    match cluster().and_then(|()| accounting()) {
        Ok(()) => true,
        Err(why) => skip_or_fail(name, &why),
    }
}
