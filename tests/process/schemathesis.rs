//! Property checks of the served spec: schemathesis (from PyPI) reads `/api/openapi.yaml` from a
//! running server, generates requests from it (valid and invalid, and stateful sequences that
//! follow the ids one answer gives to the next request), and checks every response against the
//! spec: no 5xx, only documented statuses, the documented media types and headers, bodies that
//! validate against their schemas. Fixed seed, bounded time.
//!
//! Whether every request the schemas allow is accepted (`positive_data_acceptance`) is checked on
//! the routes whose rules the schemas can hold: every `GET` but the trade-off (which needs a fitted
//! surface stored), in the phases that generate requests from the schemas alone (examples,
//! coverage, fuzzing; not the stateful phase, whose requests also post). The other routes have
//! rules a static schema cannot hold: a mix must name every characteristic of *its rocket's*
//! design, a target range must lie within *that rocket's* reach, a Cpk must not pass its Cp, a
//! design's parts must fit, a `cost_table_id` must exist (422 with the field). Whether every
//! request the schemas refuse is refused (`negative_data_rejection`) is not checked. The static
//! limits (ranges, lengths, required members) are in the spec and `tests/api/openapi.rs` holds the
//! server to them.
//!
//! Needs `schemathesis` on the PATH (`pip install schemathesis`), so the test is `#[ignore]`d and a
//! plain `cargo test` lists it as ignored; `.ci/run` installs it and runs it with `-- --ignored`,
//! when a missing schemathesis fails it.

use std::process::Command;

use crate::common;

/// The checks that judge responses (schemathesis' names).
const CHECKS: &str =
    "not_a_server_error,status_code_conformance,content_type_conformance,response_headers_conformance,response_schema_conformance";
/// Seconds schemathesis may run, and examples per operation: about 1.5 min on this 2-core machine.
const MAX_TIME_S: u32 = 90;
const MAX_EXAMPLES: u32 = 25;

/// Runs schemathesis with `args` against a fresh server; its stdout, having printed the summary.
async fn schemathesis(name: &str, args: Vec<String>) -> (std::process::Output, String) {
    assert!(Command::new("schemathesis").arg("--version").output().is_ok(), "schemathesis is not on the PATH (pip install schemathesis)");
    let mut config = common::config("schemathesis", name, Some("st-token"));
    // Generated evaluations may ask for 100 000 rockets each: a small queue answers 429 (documented)
    // instead of running them all.
    config.max_queue = 20;
    let base = common::start(config).await;
    let report = std::env::temp_dir().join(format!("tolplan-schemathesis-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&report).unwrap();
    let out = tokio::task::spawn_blocking(move || {
        Command::new("schemathesis")
            // Its cache (`.schemathesis/`) goes there too, not into the checkout.
            .current_dir(&report)
            .args(["run", &format!("{base}/api/openapi.yaml"), "--url", &base])
            .args(["-H", "Authorization: Bearer st-token"])
            .args(["--seed", "1", "--workers", "1", "--no-color", "--generation-database", "none"])
            .arg("--report-dir")
            .arg(&report)
            .args(args)
            .output()
            .unwrap()
    })
    .await
    .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout).to_string();
    let summary: Vec<&str> = stdout.lines().skip_while(|l| !l.contains("SUMMARY")).collect();
    eprintln!("{}", summary.join("\n"));
    (out, stdout)
}

/// The operation counts schemathesis prints: (selected, total).
fn operations(stdout: &str) -> (usize, usize) {
    let line = stdout.lines().find_map(|l| l.trim().strip_prefix("Operations:")).unwrap_or_default().to_string();
    let counts: Vec<usize> = line.split(|c: char| !c.is_ascii_digit()).filter_map(|n| n.parse().ok()).collect();
    assert_eq!(counts.len(), 2, "operations: {line}\n{stdout}");
    (counts[0], counts[1])
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs schemathesis on the PATH (pip install schemathesis; .ci/run installs it and runs this with --ignored)"]
async fn schema_valid_requests_to_the_routes_the_schemas_can_hold_are_accepted() {
    let args = ["--checks", "positive_data_acceptance", "--phases", "examples,coverage,fuzzing", "--include-method", "GET"]
        .into_iter()
        .chain(["--exclude-operation-id", "getTradeoff", "--max-time", "40", "--max-examples", "25"])
        .map(String::from)
        .collect();
    let (out, stdout) = schemathesis("acceptance", args).await;
    assert!(out.status.success(), "schemathesis found schema-valid requests refused:\n{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    // Every GET but the trade-off: 17 of the spec's 28 operations as of this spec.
    let (selected, _) = operations(&stdout);
    assert!(selected >= 17, "{selected} operations selected:\n{stdout}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs schemathesis on the PATH (pip install schemathesis; .ci/run installs it and runs this with --ignored)"]
async fn generated_requests_get_responses_that_keep_to_the_served_spec() {
    let args = ["--checks", CHECKS, "--max-time", &MAX_TIME_S.to_string(), "--max-examples", &MAX_EXAMPLES.to_string()]
        .into_iter()
        .map(String::from)
        .collect();
    let (out, stdout) = schemathesis("run", args).await;
    assert!(out.status.success(), "schemathesis found responses that break the spec:\n{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    // It read the whole spec (it counts 26 operations of its 27 as of schemathesis 4.32: the floor
    // catches a spec it could not read), and both generating phases passed on every one.
    let (selected, total) = operations(&stdout);
    assert!(selected == total && selected >= 26, "operations: {selected}/{total}\n{stdout}");
    let passed = format!("{selected} passed");
    assert!(stdout.matches(&passed).count() >= 2, "coverage and fuzzing did not pass on all {selected} operations:\n{stdout}");
}
