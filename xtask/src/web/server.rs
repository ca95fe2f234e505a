//! The static file server of `cargo xtask web`: `target/web/` on 127.0.0.1, one thread per
//! connection, HTTP/1.1 GET and HEAD only, every path resolved inside the served directory.

use std::fs;
use std::io::{ErrorKind, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::{self, JoinHandle};
use std::time::Duration;

/// The largest request head the server reads.
const MAX_HEAD: usize = 16 * 1024;
/// How long the server waits on a silent connection.
const IO_TIMEOUT: Duration = Duration::from_secs(10);

/// A static file server on 127.0.0.1, one thread per connection, HTTP/1.1 GET and HEAD; it
/// stops when dropped.
pub struct Server {
    /// The port it listens on.
    port: u16,
    /// Set to stop the accept loop.
    stop: Arc<AtomicBool>,
    /// The accept loop.
    thread: Option<JoinHandle<()>>,
}

impl Server {
    /// Serves `root` on `127.0.0.1:port` (0 = any free port) from a new thread; `log` prints
    /// every refused or failed request.
    pub fn start(root: PathBuf, port: u16, log: bool) -> Result<Server, String> {
        let listener = TcpListener::bind(("127.0.0.1", port))
            .map_err(|e| format!("web: cannot listen on 127.0.0.1:{port}: {e}"))?;
        let port = listener
            .local_addr()
            .map_err(|e| format!("web: the server's address: {e}"))?
            .port();
        let stop = Arc::new(AtomicBool::new(false));
        let flag = Arc::clone(&stop);
        let thread = thread::Builder::new()
            .name("web-server".into())
            .spawn(move || accept_loop(&listener, &root, &flag, log))
            .map_err(|e| format!("web: cannot start the server's thread: {e}"))?;
        Ok(Server {
            port,
            stop,
            thread: Some(thread),
        })
    }

    /// `http://127.0.0.1:PORT/`.
    pub fn url(&self) -> String {
        format!("http://127.0.0.1:{}/", self.port)
    }

    /// Serves until the process is stopped (the accept loop ends only on Ctrl-C).
    pub fn wait(mut self) -> Result<(), String> {
        match self.thread.take().map(JoinHandle::join) {
            Some(Err(_)) => Err("web: the server's thread panicked".into()),
            _ => Ok(()),
        }
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        // Wakes the blocking accept so that the loop sees the flag.
        let _ = TcpStream::connect(("127.0.0.1", self.port));
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// Accepts connections until `stop`, each answered on a thread of its own.
fn accept_loop(listener: &TcpListener, root: &Path, stop: &AtomicBool, log: bool) {
    for stream in listener.incoming() {
        if stop.load(Ordering::SeqCst) {
            break;
        }
        match stream {
            Ok(s) => {
                let root = root.to_path_buf();
                let spawned = thread::Builder::new()
                    .name("web-connection".into())
                    .spawn(move || connection(s, &root, log));
                if let Err(e) = spawned {
                    eprintln!("xtask web: cannot start a connection's thread: {e}");
                }
            }
            Err(e) => {
                eprintln!("xtask web: accept failed: {e}");
                thread::sleep(Duration::from_millis(50));
            }
        }
    }
}

/// One response: status, content type and body (the body is left out for HEAD).
#[derive(Debug)]
struct Response {
    /// The status code.
    status: u16,
    /// The `Content-Type`.
    content_type: &'static str,
    /// The file, or a line of text for an error.
    body: Vec<u8>,
}

impl Response {
    /// A plain-text error response.
    fn error(status: u16) -> Response {
        Response {
            status,
            content_type: "text/plain; charset=utf-8",
            body: format!("{status} {}\n", reason(status)).into_bytes(),
        }
    }
}

/// The reason phrase of the statuses the server sends.
fn reason(status: u16) -> &'static str {
    match status {
        200 => "OK",
        400 => "Bad Request",
        403 => "Forbidden",
        404 => "Not Found",
        405 => "Method Not Allowed",
        431 => "Request Header Fields Too Large",
        _ => "Internal Server Error",
    }
}

/// Reads one request from `stream`, answers it and closes the connection.
fn connection(mut stream: TcpStream, root: &Path, log: bool) {
    let _ = stream.set_read_timeout(Some(IO_TIMEOUT));
    let _ = stream.set_write_timeout(Some(IO_TIMEOUT));
    let Some(head) = read_head(&mut stream) else {
        let _ = write_response(&mut stream, &Response::error(431), false);
        return;
    };
    if head.is_empty() {
        return; // closed without a request (the stop signal, or a probe)
    }
    let text = String::from_utf8_lossy(&head);
    let mut words = text.lines().next().unwrap_or("").split_whitespace();
    let (method, target, version) = (words.next(), words.next(), words.next());
    let (method, response) = match (method, target, version) {
        (Some(m), Some(t), Some(v)) if v.starts_with("HTTP/1.") => (m, respond(root, m, t)),
        _ => ("?", Response::error(400)),
    };
    if log && response.status != 200 {
        eprintln!(
            "xtask web: {} {}",
            response.status,
            text.lines().next().unwrap_or("")
        );
    }
    let _ = write_response(&mut stream, &response, method != "HEAD");
}

/// The request head (through the blank line); empty when the peer sent nothing, `None` when it
/// is larger than [`MAX_HEAD`].
fn read_head(stream: &mut TcpStream) -> Option<Vec<u8>> {
    let mut head = Vec::new();
    let mut buf = [0u8; 4096];
    loop {
        let n = match stream.read(&mut buf) {
            Ok(n) => n,
            Err(_) => return Some(head),
        };
        if n == 0 {
            return Some(head);
        }
        head.extend_from_slice(buf.get(..n).unwrap_or_default());
        if head.windows(4).any(|w| w == b"\r\n\r\n") {
            return Some(head);
        }
        if head.len() > MAX_HEAD {
            return None;
        }
    }
}

/// Writes `r` (with its body when `body`).
fn write_response(stream: &mut TcpStream, r: &Response, body: bool) -> std::io::Result<()> {
    let mut head = format!(
        "HTTP/1.1 {} {}\r\nContent-Type: {}\r\nContent-Length: {}\r\nCache-Control: no-store\r\nConnection: close\r\n",
        r.status,
        reason(r.status),
        r.content_type,
        r.body.len()
    );
    if r.status == 405 {
        head.push_str("Allow: GET, HEAD\r\n");
    }
    head.push_str("\r\n");
    stream.write_all(head.as_bytes())?;
    if body {
        stream.write_all(&r.body)?;
    }
    stream.flush()
}

/// The response to `method target` for the files under `root`.
fn respond(root: &Path, method: &str, target: &str) -> Response {
    if method != "GET" && method != "HEAD" {
        return Response::error(405);
    }
    let file = match resolve(root, target) {
        Ok(f) => f,
        Err(status) => return Response::error(status),
    };
    match fs::read(&file) {
        Ok(body) => Response {
            status: 200,
            content_type: content_type(&file),
            body,
        },
        Err(e) if e.kind() == ErrorKind::NotFound => Response::error(404),
        Err(_) => Response::error(403),
    }
}

/// The file under `root` that `target` names (query and fragment stripped, percent-decoded, a
/// directory meaning its index.html), or the error status: 400 for a malformed target, 403 for
/// one that leaves `root`, 404 for a missing file.
fn resolve(root: &Path, target: &str) -> Result<PathBuf, u16> {
    let path = target.split(['?', '#']).next().unwrap_or("");
    if !path.starts_with('/') {
        return Err(400);
    }
    let decoded = percent_decode(path).ok_or(400u16)?;
    let mut file = root.to_path_buf();
    for segment in decoded.split('/') {
        match segment {
            "" | "." => {}
            ".." => return Err(403),
            s if s.contains(['\\', '\0']) => return Err(400),
            s => file.push(s),
        }
    }
    if file.is_dir() {
        file.push("index.html");
    }
    // A symbolic link may point out of the root: compare the real paths.
    let real = file.canonicalize().map_err(|_| 404u16)?;
    let real_root = root.canonicalize().map_err(|_| 404u16)?;
    if !real.starts_with(&real_root) {
        return Err(403);
    }
    if !real.is_file() {
        return Err(404);
    }
    Ok(file)
}

/// `%XX` escapes decoded; `None` for a bad escape or a result that is not UTF-8.
fn percent_decode(s: &str) -> Option<String> {
    let mut out = Vec::with_capacity(s.len());
    let mut bytes = s.bytes();
    while let Some(b) = bytes.next() {
        if b == b'%' {
            let hi = char::from(bytes.next()?).to_digit(16)?;
            let lo = char::from(bytes.next()?).to_digit(16)?;
            out.push(u8::try_from(hi * 16 + lo).ok()?);
        } else {
            out.push(b);
        }
    }
    String::from_utf8(out).ok()
}

/// The `Content-Type` of `file`, by its extension.
fn content_type(file: &Path) -> &'static str {
    let ext = file
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("html" | "htm") => "text/html; charset=utf-8",
        Some("js" | "mjs") => "text/javascript; charset=utf-8",
        Some("wasm") => "application/wasm",
        Some("css") => "text/css; charset=utf-8",
        Some("json") => "application/json",
        Some("png") => "image/png",
        Some("svg") => "image/svg+xml",
        Some("toml" | "txt" | "md") => "text/plain; charset=utf-8",
        Some("csv") => "text/csv; charset=utf-8",
        Some("ico") => "image/x-icon",
        _ => "application/octet-stream",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use super::super::scratch;

    /// Sends `request` to `port` and returns the whole answer.
    fn ask(port: u16, request: &str) -> String {
        let mut s = TcpStream::connect(("127.0.0.1", port)).unwrap();
        s.write_all(request.as_bytes()).unwrap();
        let mut out = Vec::new();
        s.read_to_end(&mut out).unwrap();
        String::from_utf8_lossy(&out).into_owned()
    }

    #[test]
    fn resolves_paths_inside_the_root_only() {
        let root = scratch("resolve");
        assert_eq!(resolve(&root, "/"), Ok(root.join("index.html")));
        assert_eq!(
            resolve(&root, "/paper.toml?x=1#f"),
            Ok(root.join("paper.toml"))
        );
        assert_eq!(
            resolve(&root, "/pkg/./sac_web_bg.wasm"),
            Ok(root.join("pkg/sac_web_bg.wasm"))
        );
        assert_eq!(resolve(&root, "/%70aper.toml"), Ok(root.join("paper.toml")));
        assert_eq!(resolve(&root, "/../etc/passwd"), Err(403));
        assert_eq!(resolve(&root, "/pkg/%2e%2e/%2e%2e/x"), Err(403));
        assert_eq!(resolve(&root, "/missing.js"), Err(404));
        assert_eq!(resolve(&root, "/pkg/"), Err(404));
        assert_eq!(resolve(&root, "paper.toml"), Err(400));
        assert_eq!(resolve(&root, "/%zz"), Err(400));
        let _ = fs::remove_dir_all(&root);
    }

    #[test]
    fn serves_files_with_their_types() {
        let root = scratch("serve");
        let server = Server::start(root.clone(), 0, false).unwrap();
        let port = server.port;
        assert!(server.url().ends_with(&format!(":{port}/")));
        let index = ask(port, "GET / HTTP/1.1\r\nHost: x\r\n\r\n");
        assert!(index.starts_with("HTTP/1.1 200 OK\r\n"), "{index}");
        assert!(index.contains("Content-Type: text/html; charset=utf-8\r\n"));
        assert!(index.contains("Cache-Control: no-store\r\n"));
        assert!(index.ends_with("<p>hi</p>"));
        let wasm = ask(port, "GET /pkg/sac_web_bg.wasm?v=2 HTTP/1.1\r\n\r\n");
        assert!(
            wasm.contains("Content-Type: application/wasm\r\n"),
            "{wasm}"
        );
        assert!(wasm.contains("Content-Length: 8\r\n"));
        let head = ask(port, "HEAD /paper.toml HTTP/1.1\r\n\r\n");
        assert!(
            head.contains("Content-Type: text/plain; charset=utf-8\r\n"),
            "{head}"
        );
        assert!(head.contains("Content-Length: 17\r\n") && head.ends_with("\r\n\r\n"));
        assert!(ask(port, "GET /nope.css HTTP/1.1\r\n\r\n").starts_with("HTTP/1.1 404 "));
        assert!(ask(port, "GET /../x HTTP/1.1\r\n\r\n").starts_with("HTTP/1.1 403 "));
        let post = ask(port, "POST / HTTP/1.1\r\n\r\n");
        assert!(post.starts_with("HTTP/1.1 405 ") && post.contains("Allow: GET, HEAD\r\n"));
        assert!(ask(port, "nonsense\r\n\r\n").starts_with("HTTP/1.1 400 "));
        drop(server);
        assert!(TcpStream::connect(("127.0.0.1", port)).is_err());
        let _ = fs::remove_dir_all(&root);
    }

    #[test]
    fn types_by_extension() {
        for (file, ty) in [
            ("a.mjs", "text/javascript; charset=utf-8"),
            ("a.JS", "text/javascript; charset=utf-8"),
            ("a.css", "text/css; charset=utf-8"),
            ("a.json", "application/json"),
            ("a.png", "image/png"),
            ("a.svg", "image/svg+xml"),
            ("a.csv", "text/csv; charset=utf-8"),
            ("a", "application/octet-stream"),
        ] {
            assert_eq!(content_type(Path::new(file)), ty, "{file}");
        }
    }
}
