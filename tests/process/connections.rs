//! The server's connections as an outside tester sees them, against the built binary: idle and
//! stalled sockets are closed after the header timeout, idle sockets (held, or re-opened as fast as
//! the server closes them) cannot keep health from answering within a second, accept errors do not
//! end the server, shutdown does not wait for ever on an event stream, requests hyper cannot parse
//! get problem documents, static paths that cannot be files get 404 (never 5xx), and bad `serve`
//! flags are refused with one line.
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

/// Sends `request` as it is on a new connection and reads until the server closes it or `within`
/// passes; what came back.
fn exchange(addr: SocketAddr, request: &[u8], within: Duration) -> String {
    let mut s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(within)).unwrap();
    s.write_all(request).unwrap();
    let mut answer = Vec::new();
    let _ = s.read_to_end(&mut answer);
    String::from_utf8_lossy(&answer).into_owned()
}

/// The status of one request sent byte for byte (no client library normalises the path), read
/// within `within`.
fn status_of(addr: SocketAddr, method: &str, path: &str, within: Duration) -> u16 {
    let text = exchange(addr, format!("{method} {path} HTTP/1.1\r\nHost: test\r\nConnection: close\r\n\r\n").as_bytes(), within);
    let status = text.split(' ').nth(1).and_then(|c| c.parse().ok());
    status.unwrap_or_else(|| panic!("{method} {}: no status line within {within:?}: {text:?}", &path[..path.len().min(60)]))
}

/// How long `GET /api/health` takes to answer 200, at most `within`.
fn health_time(addr: SocketAddr, within: Duration) -> Duration {
    let start = Instant::now();
    assert_eq!(status_of(addr, "GET", "/api/health", within), 200);
    start.elapsed()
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

/// The bound of issue 25 on health behind a flood of idle sockets.
const HEALTH_BOUND: Duration = Duration::from_secs(1);

/// Starts a server of 256 descriptors at the default header timeout (20 s: idle sockets are not
/// closed for being idle within these tests), without workers.
fn server_of_256_descriptors(name: &str) -> Server {
    let server = Server::start(name, &["--workers", "0"], Some(256), false);
    let limits = std::fs::read_to_string(format!("/proc/{}/limits", server.child.id())).unwrap_or_default();
    if !limits.is_empty() {
        assert!(limits.lines().any(|l| l.starts_with("Max open files") && l.split_whitespace().nth(3) == Some("256")), "{limits}");
    }
    server
}

#[test]
fn health_and_a_post_answer_within_a_second_behind_300_idle_sockets_at_256_descriptors() {
    let mut server = server_of_256_descriptors("nofile");
    // At 256 descriptors the server holds (256 - 64) / 2 = 96 connections. Before shedding, the
    // other 204 and health waited in the backlog until the header timeout closed a generation of
    // idle ones: 10 s and more. Now each new connection closes the one idle longest.
    let idle: Vec<TcpStream> = (0..300).map(|_| TcpStream::connect(server.addr).unwrap()).collect();
    let took = health_time(server.addr, Duration::from_secs(30));
    eprintln!("health answered in {took:?} behind 300 idle sockets");
    assert!(took < HEALTH_BOUND, "health took {took:?}");
    let body = r#"{"name": "flood", "table": {"currency": "EUR", "steps": []}}"#;
    let post = format!(
        "POST /api/cost-tables HTTP/1.1\r\nHost: test\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}",
        body.len()
    );
    let start = Instant::now();
    let answer = exchange(server.addr, post.as_bytes(), Duration::from_secs(30));
    let took = start.elapsed();
    assert!(answer.starts_with("HTTP/1.1 4") || answer.starts_with("HTTP/1.1 2"), "{answer}");
    assert!(took < HEALTH_BOUND, "a POST took {took:?}");
    assert_eq!(status_of(server.addr, "GET", "/", Duration::from_secs(30)), 200);
    // The oldest idle sockets were the ones closed.
    let closed = idle
        .iter()
        .filter(|s| {
            s.set_nonblocking(true).unwrap();
            let mut b = [0u8; 1];
            matches!((&**s).read(&mut b), Ok(0))
        })
        .count();
    assert!(closed >= 300 - 96, "only {closed} idle sockets were closed");
    assert!(server.alive(), "the server died");
}

#[test]
fn health_answers_every_probe_while_a_client_reopens_every_socket_the_server_closes() {
    use std::sync::Arc;
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
    let mut server = server_of_256_descriptors("reopen");
    let addr = server.addr;
    let stop = Arc::new(AtomicBool::new(false));
    let reopened = Arc::new(AtomicUsize::new(0));
    // 300 idle sockets, each opened again as soon as the server closes it.
    let flood = {
        let (stop, reopened) = (stop.clone(), reopened.clone());
        std::thread::spawn(move || {
            let open = || {
                let s = TcpStream::connect(addr).unwrap();
                s.set_nonblocking(true).unwrap();
                s
            };
            let mut sockets: Vec<TcpStream> = (0..300).map(|_| open()).collect();
            let mut b = [0u8; 1];
            while !stop.load(Ordering::Relaxed) {
                for s in sockets.iter_mut() {
                    if !matches!(s.read(&mut b), Err(ref e) if e.kind() == ErrorKind::WouldBlock) {
                        *s = open();
                        reopened.fetch_add(1, Ordering::Relaxed);
                    }
                }
                std::thread::sleep(Duration::from_millis(5));
            }
        })
    };
    std::thread::sleep(Duration::from_millis(500));
    // Issue 25: 0 of 7 probes over 45 s answered.
    let mut times = Vec::new();
    for _ in 0..7 {
        times.push(health_time(addr, Duration::from_secs(30)));
        std::thread::sleep(Duration::from_millis(500));
    }
    stop.store(true, Ordering::Relaxed);
    flood.join().unwrap();
    let reopened = reopened.load(Ordering::Relaxed);
    eprintln!("health probes answered in {times:?}; the flood re-opened {reopened} sockets");
    assert!(times.iter().all(|t| *t < HEALTH_BOUND), "{times:?}");
    assert!(reopened >= 7, "the server closed only {reopened} sockets of the flood");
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

/// The status, the media type and the problem body of an answer read off the socket.
fn problem_of(answer: &str) -> (u16, String, serde_json::Value) {
    let (head, body) = answer.split_once("\r\n\r\n").unwrap_or_else(|| panic!("no head: {answer:?}"));
    let status = head.split(' ').nth(1).and_then(|c| c.parse().ok()).unwrap_or_else(|| panic!("{head}"));
    let field =
        |name: &str| head.lines().find_map(|l| l.to_ascii_lowercase().strip_prefix(&format!("{name}:")).map(|v| v.trim().to_string()));
    assert_eq!(field("content-length"), Some(body.len().to_string()), "{head}");
    let problem = serde_json::from_str(body).unwrap_or_else(|e| panic!("{e}: {body:?}"));
    (status, field("content-type").unwrap_or_default(), problem)
}

#[test]
fn requests_hyper_cannot_parse_get_problem_documents() {
    let server = Server::start("unparsed", &[], None, false);
    let within = Duration::from_secs(30);
    let many_fields: String = (0..120).map(|i| format!("X-Field-{i}: v\r\n")).collect();
    let cases: [(&str, String, u16, &str, &str); 4] = [
        (
            "a bad Content-Length",
            "POST /api/evaluations HTTP/1.1\r\nHost: test\r\nContent-Length: abc\r\n\r\n".into(),
            400,
            "bad_request",
            "content-length",
        ),
        (
            "a control byte in a header",
            "GET /api/health HTTP/1.1\r\nHost: test\r\nX-Note: a\x01b\r\n\r\n".into(),
            400,
            "bad_request",
            "header",
        ),
        (
            "a head over 64 KiB",
            format!("GET /api/health HTTP/1.1\r\nHost: test\r\nX-Big: {}\r\n\r\n", "a".repeat(100_000)),
            431,
            "header_too_large",
            "65536 bytes",
        ),
        (
            "120 header fields",
            format!("GET /api/health HTTP/1.1\r\nHost: test\r\n{many_fields}\r\n"),
            431,
            "header_too_large",
            "100 header fields",
        ),
    ];
    for (what, request, status, code, said) in cases {
        let answer = exchange(server.addr, request.as_bytes(), within);
        let (got, media, problem) = problem_of(&answer);
        assert_eq!(got, status, "{what}: {answer}");
        assert_eq!(media, "application/problem+json", "{what}: {answer}");
        assert_eq!(problem["code"], code, "{what}: {problem}");
        assert_eq!(problem["status"], status, "{what}: {problem}");
        assert!(problem["detail"].as_str().unwrap().contains(said), "{what}: {problem}");
        assert!(answer.to_ascii_lowercase().contains("\r\nconnection: close\r\n"), "{what}: {answer}");
    }
    // A good request and a bad one in one packet: the first is answered as ever, then the problem.
    let pipelined = "GET /api/health HTTP/1.1\r\nHost: test\r\n\r\nGET /api/health HTTP/1.1\r\nContent-Length: x\r\n\r\n";
    let answer = exchange(server.addr, pipelined.as_bytes(), within);
    let second = answer.find("HTTP/1.1 400").unwrap_or_else(|| panic!("{answer}"));
    assert!(answer.starts_with("HTTP/1.1 200 OK\r\n") && answer[..second].contains(r#""status":"ok""#), "{answer}");
    assert_eq!(problem_of(&answer[second..]).2["code"], "bad_request", "{answer}");
    // An HTTP/2 preface: hyper answers nothing, and nothing is made up for it.
    assert_eq!(exchange(server.addr, b"PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n", within), "");
    assert_eq!(status_of(server.addr, "GET", "/api/health", within), 200);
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
