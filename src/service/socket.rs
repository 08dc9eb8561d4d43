//! One connection's socket as hyper sees it. It does two things on the way through:
//!
//! - **A problem in place of hyper's own error answers.** On a request head it cannot parse (a
//!   Content-Length that is not a number, a control byte in a header, a method or URI that is not
//!   one) hyper answers 400, and on a head over [`MAX_HEAD_BYTES`] or [`MAX_HEADERS`] fields 431,
//!   by itself and without a body: the router never sees such a request, and hyper 1 has no
//!   setting to turn that answer off or shape it. So this socket holds back a write that is such
//!   an answer (a whole response head of 400, 414 or 431 with `content-length: 0` and no
//!   `content-type`, which no answer of the router is: its errors are problems with a body), and
//!   once hyper has given the connection up with its parse error, [`Socket::finish`] sends a
//!   problem document with the same status (and hyper's `date`) in its place, closes the socket
//!   for writing and reads what is left of the request for up to [`CLOSE_LINGER`], so that the
//!   kernel does not reset the connection (and drop the answer) over unread bytes. A held write
//!   that turns out not to end the connection (hyper reads or writes again) goes out unchanged,
//!   and so does one the connection ends on without a parse error: nothing hyper writes is lost.
//!   An HTTP/2 preface is a parse error hyper answers with nothing; it gets nothing still.
//! - **Flushes**, reported to the connection's [`Activity`]: after a response the flush is when the
//!   connection is idle again (see `service::shedding`).

use std::io;
use std::pin::Pin;
use std::sync::Arc;
use std::task::{Context, Poll, ready};
use std::time::Duration;

use axum::http::StatusCode;
use tokio::io::{AsyncRead, AsyncReadExt, AsyncWrite, AsyncWriteExt, ReadBuf};
use tokio::net::TcpStream;

use super::error::{PROBLEM_JSON, Problem, code_of};
use super::shedding::Activity;

/// Largest request head read, bytes, the request line included (hyper's `max_header_size`): far
/// over what browsers send (their cookies are capped at 4 kB each), and it bounds what an idle
/// connection can make the server hold (hyper's default, its ~400 kB read buffer, allowed
/// 3.2 GB over 8192 connections). Over it: 431.
pub const MAX_HEAD_BYTES: usize = 64 << 10;
/// Most header fields in a request: hyper's default, left unset (setting it moves hyper's field
/// array from the stack to the heap, about 5 % slower by its documentation). Over it: 431.
pub const MAX_HEADERS: usize = 100;
/// How long a connection whose request could not be parsed is kept after its answer, at most, to
/// write the answer and read what the client was still sending.
pub const CLOSE_LINGER: Duration = Duration::from_secs(2);
/// Most bytes read and dropped in that time.
const LINGER_MAX_BYTES: u64 = 1 << 20;

/// The statuses hyper answers by itself, without a body, on a request it cannot parse.
const HYPER_OWN_STATUSES: [StatusCode; 3] =
    [StatusCode::BAD_REQUEST, StatusCode::URI_TOO_LONG, StatusCode::REQUEST_HEADER_FIELDS_TOO_LARGE];

/// A write held back, and how much of it has gone out since it was released as it was.
#[derive(Debug)]
struct Held {
    bytes: Vec<u8>,
    sent: usize,
}

/// A TCP connection's socket, as described in the module's text.
#[derive(Debug)]
pub struct Socket {
    stream: TcpStream,
    activity: Arc<Activity>,
    held: Option<Held>,
}

impl Socket {
    pub fn new(stream: TcpStream, activity: Arc<Activity>) -> Self {
        Socket { stream, activity, held: None }
    }

    /// Sends out a held write after all (hyper went on with the connection).
    fn poll_release(&mut self, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        while let Some(held) = self.held.as_mut() {
            if held.sent == held.bytes.len() {
                self.held = None;
                break;
            }
            let n = ready!(Pin::new(&mut self.stream).poll_write(cx, &held.bytes[held.sent..]))?;
            if n == 0 {
                return Poll::Ready(Err(io::ErrorKind::WriteZero.into()));
            }
            held.sent += n;
        }
        Poll::Ready(Ok(()))
    }

    /// After hyper is done with the connection (`ended` is how): the problem in place of hyper's
    /// held answer when it ended on a request it could not parse, or a held write as it was;
    /// then the socket is closed for writing. Bounded by [`CLOSE_LINGER`].
    pub async fn finish(mut self, ended: &hyper::Result<()>) {
        let (answer, replaced) = match (self.held.take(), ended) {
            (Some(held), Err(e)) if e.is_parse() => (problem_in_place_of(&held.bytes, e), true),
            (Some(held), _) => (held.bytes[held.sent..].to_vec(), false),
            (None, _) => (Vec::new(), false),
        };
        let stream = &mut self.stream;
        let _ = tokio::time::timeout(CLOSE_LINGER, async move {
            stream.write_all(&answer).await?;
            stream.shutdown().await?;
            if replaced {
                // The rest of a head over the limit, say: unread, it would make the kernel answer
                // the client's next segment with a reset, which can discard our answer unread.
                let mut rest = stream.take(LINGER_MAX_BYTES);
                tokio::io::copy(&mut rest, &mut tokio::io::sink()).await?;
            }
            Ok::<(), io::Error>(())
        })
        .await;
    }
}

/// Whether `bytes`, one write of hyper's, are a bodiless answer of its own to a request it could
/// not parse: a whole response head (and nothing after it) with one of [`HYPER_OWN_STATUSES`],
/// `content-length: 0` and no `content-type`.
fn is_hypers_own_answer(bytes: &[u8]) -> bool {
    // Every write passes here: the cheap test first, which rules out all but 4xx heads.
    if !bytes.starts_with(b"HTTP/1.1 4") {
        return false;
    }
    let Some(head) = bytes.strip_suffix(b"\r\n\r\n") else { return false };
    let Ok(head) = std::str::from_utf8(head) else { return false };
    if head.contains("\r\n\r\n") {
        return false;
    }
    let mut lines = head.split("\r\n");
    let own_status = lines.next().and_then(status_of).is_some_and(|s| HYPER_OWN_STATUSES.contains(&s));
    let fields: Vec<String> = lines.map(str::to_ascii_lowercase).collect();
    own_status
        && fields.iter().any(|f| f.strip_prefix("content-length:").is_some_and(|v| v.trim() == "0"))
        && !fields.iter().any(|f| f.starts_with("content-type:"))
}

/// The status of an HTTP/1.1 status line (`HTTP/1.1 400 Bad Request`).
fn status_of(line: &str) -> Option<StatusCode> {
    let code = line.strip_prefix("HTTP/1.1 ")?.get(..3)?;
    StatusCode::from_bytes(code.as_bytes()).ok()
}

/// The answer sent instead of hyper's `head`: its status line and fields (the `date`), a problem
/// body saying what could not be read, `connection: close`.
fn problem_in_place_of(head: &[u8], error: &hyper::Error) -> Vec<u8> {
    let text = String::from_utf8_lossy(head);
    let mut lines = text.trim_end().split("\r\n");
    let status_line = lines.next().unwrap_or_default();
    let status = status_of(status_line).unwrap_or(StatusCode::BAD_REQUEST);
    let detail = match status {
        StatusCode::REQUEST_HEADER_FIELDS_TOO_LARGE => {
            format!("the request's head is over the limit of {MAX_HEAD_BYTES} bytes or {MAX_HEADERS} header fields")
        }
        StatusCode::URI_TOO_LONG => "the request's URI is too long".to_string(),
        // hyper's words name the part: "invalid content-length parsed", "invalid HTTP header parsed".
        _ => format!("the request could not be read ({error}); nothing was done"),
    };
    let body = serde_json::to_vec(&Problem::new(status, code_of(status), detail, None)).unwrap_or_default();
    let mut out = format!("{status_line}\r\n");
    for field in lines {
        let name = field.split(':').next().unwrap_or_default().trim();
        if !(name.eq_ignore_ascii_case("content-length") || name.eq_ignore_ascii_case("connection")) {
            out.push_str(field);
            out.push_str("\r\n");
        }
    }
    out.push_str(&format!("content-type: {PROBLEM_JSON}\r\ncontent-length: {}\r\nconnection: close\r\n\r\n", body.len()));
    let mut out = out.into_bytes();
    out.extend_from_slice(&body);
    out
}

impl AsyncRead for Socket {
    fn poll_read(self: Pin<&mut Self>, cx: &mut Context<'_>, buf: &mut ReadBuf<'_>) -> Poll<io::Result<()>> {
        let this = self.get_mut();
        ready!(this.poll_release(cx))?;
        Pin::new(&mut this.stream).poll_read(cx, buf)
    }
}

impl AsyncWrite for Socket {
    fn poll_write(self: Pin<&mut Self>, cx: &mut Context<'_>, buf: &[u8]) -> Poll<io::Result<usize>> {
        let this = self.get_mut();
        ready!(this.poll_release(cx))?;
        if is_hypers_own_answer(buf) {
            this.held = Some(Held { bytes: buf.to_vec(), sent: 0 });
            return Poll::Ready(Ok(buf.len()));
        }
        Pin::new(&mut this.stream).poll_write(cx, buf)
    }

    fn poll_write_vectored(self: Pin<&mut Self>, cx: &mut Context<'_>, bufs: &[io::IoSlice<'_>]) -> Poll<io::Result<usize>> {
        let this = self.get_mut();
        ready!(this.poll_release(cx))?;
        let mut written = bufs.iter().filter(|b| !b.is_empty());
        if let (Some(only), None) = (written.next(), written.next())
            && is_hypers_own_answer(only)
        {
            this.held = Some(Held { bytes: only.to_vec(), sent: 0 });
            return Poll::Ready(Ok(only.len()));
        }
        Pin::new(&mut this.stream).poll_write_vectored(cx, bufs)
    }

    fn is_write_vectored(&self) -> bool {
        self.stream.is_write_vectored()
    }

    fn poll_flush(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        let this = self.get_mut();
        let flushed = ready!(Pin::new(&mut this.stream).poll_flush(cx));
        if flushed.is_ok() {
            this.activity.flushed();
        }
        Poll::Ready(flushed)
    }

    fn poll_shutdown(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        let this = self.get_mut();
        ready!(this.poll_release(cx))?;
        Pin::new(&mut this.stream).poll_shutdown(cx)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const HYPER_400: &[u8] =
        b"HTTP/1.1 400 Bad Request\r\nconnection: close\r\ncontent-length: 0\r\ndate: Thu, 24 Dec 2026 18:11:05 GMT\r\n\r\n";

    #[test]
    fn only_hypers_own_bodiless_answers_are_held() {
        assert!(is_hypers_own_answer(HYPER_400));
        assert!(is_hypers_own_answer(
            b"HTTP/1.1 431 Request Header Fields Too Large\r\nconnection: close\r\ncontent-length: 0\r\ndate: x\r\n\r\n"
        ));
        // The router's errors are problems with a type and a body.
        assert!(!is_hypers_own_answer(b"HTTP/1.1 400 Bad Request\r\ncontent-type: application/problem+json\r\ncontent-length: 0\r\n\r\n"));
        assert!(!is_hypers_own_answer(b"HTTP/1.1 400 Bad Request\r\ncontent-length: 12\r\n\r\n"));
        assert!(!is_hypers_own_answer(b"HTTP/1.1 404 Not Found\r\ncontent-length: 0\r\n\r\n"));
        assert!(!is_hypers_own_answer(b"HTTP/1.1 200 OK\r\ncontent-length: 0\r\n\r\n"));
        // A head followed by anything (a body, a second message), or half a head.
        assert!(!is_hypers_own_answer(&[HYPER_400, b"x"].concat()));
        assert!(!is_hypers_own_answer(&HYPER_400[..40]));
        assert!(!is_hypers_own_answer(b"0\r\n\r\n"));
    }

    #[test]
    fn the_problem_keeps_hypers_status_and_date_and_has_a_body() {
        let answer = String::from_utf8(problem_in_place_of(HYPER_400, &parse_error())).unwrap();
        let (head, body) = answer.split_once("\r\n\r\n").unwrap();
        assert!(head.starts_with("HTTP/1.1 400 Bad Request\r\n"), "{head}");
        assert!(head.contains("\r\ndate: Thu, 24 Dec 2026 18:11:05 GMT"), "{head}");
        assert!(head.contains("\r\ncontent-type: application/problem+json"), "{head}");
        assert!(head.contains("\r\nconnection: close"), "{head}");
        assert_eq!(head.matches("content-length").count(), 1, "{head}");
        assert!(head.contains(&format!("content-length: {}", body.len())), "{head}");
        let v: serde_json::Value = serde_json::from_str(body).unwrap();
        assert_eq!((v["status"].as_u64(), v["code"].as_str()), (Some(400), Some("bad_request")), "{v}");
        assert!(v["detail"].as_str().unwrap().contains("invalid"), "{v}");
    }

    /// A parse error as hyper makes it: from a server connection fed a bad head.
    fn parse_error() -> hyper::Error {
        let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap();
        rt.block_on(async {
            let (client, server) = tokio::io::duplex(4096);
            let serve = hyper::server::conn::http1::Builder::new().serve_connection(
                hyper_util::rt::TokioIo::new(server),
                hyper::service::service_fn(|_| async { Ok::<_, std::convert::Infallible>(hyper::Response::new(String::new())) }),
            );
            let mut client = client;
            client.write_all(b"GET / HTTP/1.1\r\ncontent-length: x\r\n\r\n").await.unwrap();
            serve.await.unwrap_err()
        })
    }
}
