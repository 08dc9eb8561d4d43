//! The database password, from each of its three places, against a PostgreSQL cluster that checks
//! it (issue 25, item 7): `--db-password-file`, the `--db` URL percent-encoded, and `PGPASSWORD`.
//! A password of URL delimiters, a `%`, a space and a non-ASCII letter; a wrong or missing one is
//! one line that shows neither; a worker given the file keeps it out of its command line, and its
//! sessions, named after it, are one connection (`pg_stat_activity`).
//!
//! The cluster is the test's own (`.ci/postgres` with `TOLPLAN_PG_PASSWORD_FILE`, port 54349): the
//! other tests' cluster trusts every connection and so cannot tell a password from none.

use std::process::{Command, Output};
use std::time::{Duration, Instant};

use crate::common;

const PORT: &str = "54349";
const PASSWORD: &str = "p@ss:w/rd%41#?& é";

fn tolplan(args: &[&str], envs: &[(&str, &str)]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tolplan")).args(args).env_remove("PGPASSWORD").envs(envs.iter().copied()).output().unwrap()
}

#[tokio::test]
#[ignore = "needs PostgreSQL's server programs: .ci/postgres starts a cluster of the test's own with password authentication (.ci/run runs it with --ignored)"]
async fn the_password_comes_from_a_file_the_url_or_pgpassword_and_is_never_shown() {
    let dir = std::env::temp_dir().join(format!("tolplan-passwords-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("password");
    std::fs::write(&file, format!("{PASSWORD}\n")).unwrap();
    let wrong = dir.join("wrong");
    std::fs::write(&wrong, "not-the-password-4711\n").unwrap();
    let out = Command::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.ci/postgres"))
        .env("TOLPLAN_PG_PORT", PORT)
        .env("TOLPLAN_PG_PASSWORD_FILE", &file)
        .output()
        .unwrap();
    assert!(out.status.success(), ".ci/postgres: {}", String::from_utf8_lossy(&out.stderr));
    let base = String::from_utf8(out.stdout).unwrap().trim().to_string();
    let db = tolplan::store::fresh_database_url(&base, "passwords");
    let (f, w) = (file.to_str().unwrap(), wrong.to_str().unwrap());

    let refused = |out: Output, what: &str| {
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{what}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{what}: one line, got {err:?}");
        assert!(err.contains("password authentication failed") || err.contains("password"), "{what}: {err}");
        assert!(!err.contains("not-the-password") && !err.contains("p@ss"), "{what} showed a password: {err}");
    };
    refused(tolplan(&["migrate", "--db", &db], &[]), "no password");
    refused(tolplan(&["migrate", "--db", &db, "--db-password-file", w], &[]), "a wrong file");

    let migrated = |out: Output, what: &str| {
        assert!(out.status.success(), "{what}: {}", String::from_utf8_lossy(&out.stderr));
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(text.contains("is migrated") && !text.contains("p@ss"), "{what}: {text}");
    };
    migrated(tolplan(&["migrate", "--db", &db, "--db-password-file", f], &[]), "the file");
    let mut in_url = url::Url::parse(&db).unwrap();
    let encoded: String = percent_encoding::utf8_percent_encode(PASSWORD, percent_encoding::NON_ALPHANUMERIC).to_string();
    in_url.set_password(Some(&encoded)).unwrap();
    migrated(tolplan(&["migrate", "--db", in_url.as_str()], &[]), "the URL, percent-encoded");
    migrated(tolplan(&["migrate", "--db", &db], &[("PGPASSWORD", PASSWORD)]), "PGPASSWORD");

    // A worker with the file: not on its command line, and two connections (its batches' and its
    // listener's), named after it.
    let (mut worker, line) = common::spawn_tolplan(None, &["worker", "--db", &db, "--db-password-file", f], &[]);
    assert!(line.starts_with("working on") && !line.contains("p@ss"), "{line}");
    let cmdline = std::fs::read(format!("/proc/{}/cmdline", worker.id())).unwrap();
    assert!(!String::from_utf8_lossy(&cmdline).contains("p@ss"), "the password is on the worker's command line");
    let store = tolplan::store::Store::open_with(
        std::path::Path::new(&db),
        &tolplan::store::DbOptions { password: Some(tolplan::store::Password::from_file_text(PASSWORD)), ..Default::default() },
    )
    .await
    .unwrap();
    let name = format!("tolplan worker {}", worker.id());
    let deadline = Instant::now() + Duration::from_secs(10);
    let held = loop {
        let n: i64 = sqlx::query_scalar("SELECT COUNT(*)::BIGINT FROM pg_stat_activity WHERE application_name = $1")
            .bind(&name)
            .fetch_one(&store.pool)
            .await
            .unwrap();
        if n >= 2 || Instant::now() > deadline {
            break n;
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    };
    worker.kill().unwrap();
    let _ = worker.wait();
    // One for its batches, one listening for new work (LISTEN/NOTIFY): both authenticated with the
    // password from the file.
    assert_eq!(held, 2, "a worker with one batch at a time holds one connection and its listener");
    std::fs::remove_dir_all(&dir).ok();
}
