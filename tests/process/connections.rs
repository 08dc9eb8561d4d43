//! The server's connections as an outside tester sees them, against the built binary: idle and
//! stalled sockets are closed after the header timeout, idle sockets cannot starve the server of
//! file descriptors, accept errors do not end it, shutdown does not wait for ever on an event
//! stream, static paths that cannot be files get 404 (never 5xx), and bad `serve` flags are refused
//! with one line.
#![cfg(unix)]

use std::io::{BufRead, BufReader, ErrorKind, Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::os::unix::process::CommandExt;
use std::path::PathBuf;
use std::process::{Child, ChildStdout, Command, Stdio};
use std::time::{Duration, Instant};

use tolplan::service::{ServeConfig, ServeError, serve};

use crate::common;

/// A `tolplan serve` on port 0 with a fresh database, killed when dropped.
struct Server {
    child: Child,
    addr: SocketAddr,
    dir: PathBuf,
    _stdout: BufReader<ChildStdout>,
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

impl Server {
    /// Starts the server with `args` after the bind and the database; `open_files` sets its
    /// RLIMIT_NOFILE (soft and hard) before it starts; its log (at `warn`) goes to `log` when given.
    fn start(name: &str, args: &[&str], open_files: Option<u64>, log: bool) -> Server {
        let dir = std::env::temp_dir().join(format!("tolplan-connections-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_tolplan"));
        cmd.args(["serve", "--bind", "127.0.0.1:0", "--db", dir.join("test.db").to_str().unwrap()])
            .args(args)
            .env("RUST_LOG", "warn")
            .stdout(Stdio::piped())
            .stderr(if log { Stdio::from(std::fs::File::create(dir.join("log")).unwrap()) } else { Stdio::null() });
        if let Some(n) = open_files {
            // SAFETY: between fork and exec only setrlimit runs, which is async-signal-safe.
            unsafe {
                cmd.pre_exec(move || {
                    let limit = libc::rlimit { rlim_cur: n as libc::rlim_t, rlim_max: n as libc::rlim_t };
                    if libc::setrlimit(libc::RLIMIT_NOFILE, &limit) != 0 {
                        return Err(std::io::Error::last_os_error());
                    }
                    Ok(())
                });
            }
        }
        let mut child = cmd.spawn().unwrap();
        let mut stdout = BufReader::new(child.stdout.take().unwrap());
        let mut line = String::new();
        stdout.read_line(&mut line).unwrap();
        let addr = line.trim().strip_prefix("listening on http://").unwrap_or_else(|| panic!("first line {line:?}")).parse().unwrap();
        Server { child, addr, dir, _stdout: stdout }
    }

    fn log(&self) -> String {
        std::fs::read_to_string(self.dir.join("log")).unwrap_or_default()
    }

    fn alive(&mut self) -> bool {
        self.child.try_wait().unwrap().is_none()
    }
}

/// The status of one request sent byte for byte (no client library normalises the path), read
/// within `within`.
fn status_of(addr: SocketAddr, method: &str, path: &str, within: Duration) -> u16 {
    let mut s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(within)).unwrap();
    write!(s, "{method} {path} HTTP/1.1\r\nHost: test\r\nConnection: close\r\n\r\n").unwrap();
    let mut answer = Vec::new();
    let _ = s.read_to_end(&mut answer);
    let text = String::from_utf8_lossy(&answer);
    let status = text.split(' ').nth(1).and_then(|c| c.parse().ok());
    status.unwrap_or_else(|| panic!("{method} {}: no status line within {within:?}: {text:?}", &path[..path.len().min(60)]))
}

/// Reads one response with a `content-length` from a kept-alive connection; returns its status.
fn read_response(s: &mut TcpStream) -> u16 {
    let mut head = Vec::new();
    let mut byte = [0u8];
    while !head.ends_with(b"\r\n\r\n") {
        s.read_exact(&mut byte).expect("a response head");
        head.push(byte[0]);
    }
    let head = String::from_utf8(head).unwrap();
    let length: usize = head
        .lines()
        .find_map(|l| l.to_ascii_lowercase().strip_prefix("content-length:").map(|v| v.trim().parse().unwrap()))
        .expect("a content-length");
    let mut body = vec![0u8; length];
    s.read_exact(&mut body).unwrap();
    head.split(' ').nth(1).unwrap().parse().unwrap()
}

/// How long until the server closes `s` (end of file or reset), if it does within `bound`.
fn closed_within(s: &mut TcpStream, bound: Duration) -> Option<Duration> {
    let start = Instant::now();
    let mut buf = [0u8; 4096];
    loop {
        let left = bound.checked_sub(start.elapsed())?;
        s.set_read_timeout(Some(left.max(Duration::from_millis(1)))).unwrap();
        match s.read(&mut buf) {
            Ok(0) => return Some(start.elapsed()),
            Ok(_) => {} // a 408 for a stalled head, say
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => return None,
            Err(_) => return Some(start.elapsed()), // reset
        }
    }
}

/// Generous slack over a timeout for a loaded two-core machine.
const SLACK: Duration = Duration::from_secs(10);

#[test]
fn silent_stalled_and_idle_kept_alive_connections_are_closed_after_the_header_timeout() {
    let timeout = Duration::from_secs(2);
    let server = Server::start("idle", &["--header-timeout-s", "2"], None, false);
    let mut silent = TcpStream::connect(server.addr).unwrap();
    let mut stalled = TcpStream::connect(server.addr).unwrap();
    stalled.write_all(b"GET /api/health HTTP/1.1\r\nHost: test\r\nAccept: appl").unwrap();
    let opened = Instant::now();

    // Kept alive: a second request on the same connection is answered, then it idles.
    let mut kept = TcpStream::connect(server.addr).unwrap();
    kept.write_all(b"GET /api/health HTTP/1.1\r\nHost: test\r\n\r\n").unwrap();
    assert_eq!(read_response(&mut kept), 200);
    std::thread::sleep(Duration::from_millis(300));
    kept.write_all(b"GET /api/health HTTP/1.1\r\nHost: test\r\n\r\n").unwrap();
    assert_eq!(read_response(&mut kept), 200);
    let idle = closed_within(&mut kept, timeout + SLACK).expect("an idle kept-alive connection stays open");
    eprintln!("kept-alive connection closed after {idle:?} idle (header timeout {timeout:?})");
    assert!(idle >= timeout / 2, "closed after {idle:?} idle, before the {timeout:?} timeout");

    for (what, s) in [("silent", &mut silent), ("stalled mid-head", &mut stalled)] {
        let left = (timeout + SLACK).saturating_sub(opened.elapsed());
        assert!(closed_within(s, left).is_some(), "a {what} connection stays open after {:?}", opened.elapsed());
        assert!(opened.elapsed() >= timeout / 2, "a {what} connection was closed after {:?}", opened.elapsed());
    }
}

#[test]
fn three_hundred_idle_sockets_do_not_starve_a_server_of_256_descriptors() {
    let mut server = Server::start("nofile", &["--header-timeout-s", "1"], Some(256), false);
    let limits = std::fs::read_to_string(format!("/proc/{}/limits", server.child.id())).unwrap_or_default();
    if !limits.is_empty() {
        assert!(limits.lines().any(|l| l.starts_with("Max open files") && l.split_whitespace().nth(3) == Some("256")), "{limits}");
    }
    let idle: Vec<TcpStream> = (0..300).map(|_| TcpStream::connect(server.addr).unwrap()).collect();
    // At 256 descriptors the server holds (256 - 64) / 2 = 96 connections; the rest wait in the
    // backlog. Each generation of 96 idle sockets is closed after the 1 s header timeout, so the
    // health request, 301st in line, is accepted after 3 generations, about 3 s. 30 s is ten times
    // that; before the limits it never answered.
    let start = Instant::now();
    assert_eq!(status_of(server.addr, "GET", "/api/health", Duration::from_secs(30)), 200);
    let took = start.elapsed();
    assert!(took < Duration::from_secs(30), "health took {took:?}");
    assert!(server.alive(), "the server died");
    assert_eq!(status_of(server.addr, "GET", "/api/health", Duration::from_secs(30)), 200);
    assert_eq!(status_of(server.addr, "GET", "/", Duration::from_secs(30)), 200);
    drop(idle);
    assert!(server.alive(), "the server died");
}

#[test]
fn accept_errors_from_running_out_of_descriptors_are_retried() {
    // A connection limit above the descriptors: accept itself fails with EMFILE.
    let mut server = Server::start("emfile", &["--header-timeout-s", "1", "--max-connections", "1000"], Some(256), true);
    let idle: Vec<TcpStream> = (0..300).map(|_| TcpStream::connect(server.addr).unwrap()).collect();
    let start = Instant::now();
    while !server.log().contains("Too many open files") {
        assert!(start.elapsed() < Duration::from_secs(30), "no accept error in the log: {}", server.log());
        std::thread::sleep(Duration::from_millis(50));
    }
    // Idle sockets close after 1 s; the server accepts again as descriptors come back.
    assert_eq!(status_of(server.addr, "GET", "/api/health", Duration::from_secs(30)), 200);
    assert!(server.alive(), "the server died");
    drop(idle);
    assert_eq!(status_of(server.addr, "GET", "/app.js", Duration::from_secs(30)), 200);
    assert!(server.alive(), "the server died");
}

#[test]
fn shutdown_does_not_wait_for_ever_on_an_event_stream() {
    let mut server = Server::start("sse", &["--header-timeout-s", "1", "--shutdown-grace-s", "1"], None, false);
    let base = format!("http://{}", server.addr);
    let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap();
    let body = serde_json::json!({ "mix": { "warhead": "LQ", "warhead_chamber": "LQ", "propellant": "LQ", "nozzle": "LQ" }, "samples": 20000, "seed": 9 });
    let posted: serde_json::Value = rt.block_on(async {
        reqwest::Client::new().post(format!("{base}/api/evaluations")).json(&body).send().await.unwrap().json().await.unwrap()
    });
    let job = posted["job"]["id"].as_i64().unwrap();

    let mut events = TcpStream::connect(server.addr).unwrap();
    write!(events, "GET /api/jobs/{job}/events HTTP/1.1\r\nHost: test\r\n\r\n").unwrap();
    events.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    // The header timeout does not cut a streaming response: events still come after 2.5 s.
    let start = Instant::now();
    let mut buf = [0u8; 4096];
    let mut last_event_at = Duration::ZERO;
    while start.elapsed() < Duration::from_millis(2500) {
        let n = events.read(&mut buf).expect("the event stream");
        assert!(n > 0, "the event stream ended after {:?}", start.elapsed());
        last_event_at = start.elapsed();
    }
    assert!(last_event_at >= Duration::from_secs(2), "{last_event_at:?}");

    // SIGTERM with the stream open: the server closes it after the 1 s grace and exits cleanly.
    assert_eq!(unsafe { libc::kill(server.child.id() as libc::pid_t, libc::SIGTERM) }, 0);
    let start = Instant::now();
    let exit = loop {
        if let Some(s) = server.child.try_wait().unwrap() {
            break s;
        }
        assert!(start.elapsed() < Duration::from_secs(20), "the server did not stop on SIGTERM with an event stream open");
        std::thread::sleep(Duration::from_millis(20));
    };
    assert!(exit.success(), "exit status {exit}");
    assert!(closed_within(&mut events, SLACK).is_some(), "the event stream stayed open");
}

#[test]
fn static_paths_that_cannot_be_files_get_404_and_never_5xx() {
    let server = Server::start("static", &[], None, false);
    let within = Duration::from_secs(30);
    let long_name = format!("/{}", "a".repeat(300));
    let long_path = format!("/{}", "abcdefghij/".repeat(450));
    let long_name_deep = format!("/examples/{}.json", "b".repeat(300));
    let hostile = [
        "/%00",
        "/app.js%00",
        "/index.html%00.js",
        long_name.as_str(),
        long_name_deep.as_str(),
        long_path.as_str(),
        "/..%2f..%2fetc/passwd",
        "/../../etc/passwd",
        "/%2e%2e/%2e%2e/etc/passwd",
        "/%2e%2e%2f%2e%2e%2fCargo.toml",
        "/a%0ab",
        "/%01",
        "/%7f",
        "/%ff%fe",
        "/app.js/x",
        "/nothing-here.js",
    ];
    for path in hostile {
        for method in ["GET", "HEAD"] {
            let status = status_of(server.addr, method, path, within);
            assert!(matches!(status, 400 | 404), "{method} {}… answered {status}", &path[..path.len().min(40)]);
        }
    }
    for path in ["/", "/app.js", "/style.css", "/index.html", "/api/health"] {
        for method in ["GET", "HEAD"] {
            assert_eq!(status_of(server.addr, method, path, within), 200, "{method} {path}");
        }
    }
    // The API keeps its own 404.
    assert_eq!(status_of(server.addr, "GET", "/api/%00", within), 404);
}

#[test]
fn bad_serve_flags_exit_1_with_one_line_naming_the_flag() {
    let dir = std::env::temp_dir().join(format!("tolplan-connections-{}-flags", std::process::id()));
    let db = dir.join("test.db");
    let cases: &[(&[&str], &str)] = &[
        (&["--lease-s", "nan"], "--lease-s"),
        (&["--lease-s", "inf"], "--lease-s"),
        (&["--lease-s", "0"], "--lease-s"),
        (&["--lease-s", "-1"], "--lease-s"),
        (&["--lease-s", "0.5"], "--lease-s"),
        (&["--lease-s", "1e9"], "--lease-s"),
        (&["--max-queue", "0"], "--max-queue"),
        (&["--batch-samples", "0"], "--batch-samples"),
        (&["--batch-samples", "100001"], "--batch-samples"),
        (&["--workers", "33"], "--workers"),
        (&["--max-connections", "0"], "--max-connections"),
        (&["--max-connections", "2000000"], "--max-connections"),
        (&["--header-timeout-s", "0"], "--header-timeout-s"),
        (&["--header-timeout-s", "nan"], "--header-timeout-s"),
        (&["--header-timeout-s", "-1"], "--header-timeout-s"),
        (&["--header-timeout-s", "301"], "--header-timeout-s"),
        (&["--shutdown-grace-s", "-1"], "--shutdown-grace-s"),
        (&["--shutdown-grace-s", "inf"], "--shutdown-grace-s"),
        (&["--cors-origin", "*"], "--cors-origin"),
        (&["--cors-origin", "https://example.com/app"], "--cors-origin"),
        (&["--api-token", "two words"], "--api-token"),
        (&["--nightly-at", "25:00"], "--nightly-at"),
    ];
    for (args, flag) in cases {
        let mut child = Command::new(env!("CARGO_BIN_EXE_tolplan"))
            .args(["serve", "--bind", "127.0.0.1:0", "--db", db.to_str().unwrap()])
            .args(*args)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let start = Instant::now();
        let status = loop {
            if let Some(s) = child.try_wait().unwrap() {
                break s;
            }
            if start.elapsed() > Duration::from_secs(30) {
                let _ = child.kill();
                let _ = child.wait();
                panic!("serve {args:?} was accepted (still running after 30 s)");
            }
            std::thread::sleep(Duration::from_millis(10));
        };
        let mut stderr = String::new();
        child.stderr.take().unwrap().read_to_string(&mut stderr).unwrap();
        assert_eq!(status.code(), Some(1), "serve {args:?}: {status}, {stderr}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "serve {args:?}: {stderr}");
        assert!(stderr.starts_with(&format!("error: {flag}: ")), "serve {args:?}: {stderr}");
    }
    assert!(!db.exists(), "a refused start created the database");
    let _ = std::fs::remove_dir_all(&dir);
}

#[tokio::test]
async fn serve_refuses_a_bad_config_built_in_code() {
    type Edit = fn(&mut ServeConfig);
    let bad: [(&str, Edit); 8] = [
        // (`--workers 0` is allowed: HTTP only, the jobs run in `tolplan worker` processes.)
        ("--lease-s", |c| c.lease_s = f64::NAN),
        ("--lease-s", |c| c.lease_s = 0.0),
        ("--lease-s", |c| c.lease_s = f64::INFINITY),
        ("--max-queue", |c| c.max_queue = 0),
        ("--workers", |c| c.workers = 33),
        ("--max-connections", |c| c.max_connections = Some(0)),
        ("--header-timeout-s", |c| c.header_timeout_s = f64::NAN),
        ("--shutdown-grace-s", |c| c.shutdown_grace_s = -1.0),
    ];
    for (flag, edit) in bad {
        let mut config = common::config("connections", "config", None);
        edit(&mut config);
        match serve(config, |_| panic!("a bad config started listening")).await {
            Err(ServeError::Invalid(e)) => assert_eq!(e.field, flag),
            other => panic!("{flag}: {other:?}"),
        }
    }
    assert!(common::config("connections", "config", None).validate().is_ok());
}
