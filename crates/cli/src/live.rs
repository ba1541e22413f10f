//! The live view of `tunnelvis term --http ADDR` (tiny_http, one thread): `/` is a page that
//! shows the emulated screen and the byte and command counts, polling `/status.json` five times a
//! second and swapping in `/screen.png` whenever the screen changed. Loopback by default.

use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use anyhow::Context;
use scene::Rgb8;

/// What the terminal publishes for the page.
#[derive(Debug, Clone, Default)]
pub struct LiveScreen {
    /// Bumped on every publication with a changed screen.
    pub version: u64,
    /// Colour-map indices, 1280 per row, top row first.
    pub indices: Arc<Vec<u8>>,
    /// Displayed colour of each index.
    pub palette: Vec<Rgb8>,
    /// Bytes received.
    pub bytes: u64,
    /// Commands decoded.
    pub commands: u64,
    /// Bytes received but not drawn yet (in the input buffer).
    pub queued: u64,
    /// Pages erased so far.
    pub pages: u64,
    /// XOFFs sent.
    pub xoffs: u64,
    /// The line has closed and the terminal stopped.
    pub done: bool,
}

/// Shared between the terminal loop and the server thread.
#[derive(Default)]
struct Shared {
    screen: LiveScreen,
    png: Option<(u64, Arc<Vec<u8>>)>,
}

/// A running live-view server.
pub struct LiveServer {
    shared: Arc<Mutex<Shared>>,
    server: Arc<tiny_http::Server>,
    thread: Option<JoinHandle<()>>,
    /// The address it listens on (with the real port when 0 was asked for).
    pub url: String,
}

const PAGE: &str = r#"<!doctype html>
<html><head><meta charset="utf-8"><title>tunnelvis term: emulated 4115</title>
<style>
html,body{margin:0;padding:0;background:#000;color:#ccc;font:14px/1.4 monospace}
#screen{display:block;width:1280px;height:1024px;image-rendering:pixelated}
#status{padding:4px 8px}
</style></head>
<body>
<img id="screen" src="/screen.png" width="1280" height="1024" alt="the emulated 4115 screen">
<div id="status">connecting…</div>
<script>
let shown = -1;
async function tick() {
  try {
    const r = await fetch('/status.json', {cache: 'no-store'});
    const s = await r.json();
    document.getElementById('status').textContent =
      s.bytes + ' bytes, ' + s.commands + ' commands, ' + s.pages + ' pages, ' +
      s.xoffs + ' XOFF' + (s.done ? ' (terminal stopped)' : '');
    if (s.version !== shown) {
      const next = new Image();
      next.onload = () => { document.getElementById('screen').src = next.src; };
      next.src = '/screen.png?v=' + s.version;
      shown = s.version;
    }
  } catch (e) {
    document.getElementById('status').textContent = 'terminal not reachable';
  }
  setTimeout(tick, 200);
}
tick();
</script>
</body></html>
"#;

fn encode(screen: &LiveScreen) -> anyhow::Result<Vec<u8>> {
    let (w, h) = (scene::TEK4115_WIDTH, scene::TEK4115_HEIGHT);
    let mut img = image::RgbImage::new(w, h);
    if screen.indices.len() == (w * h) as usize {
        for (px, &i) in img.pixels_mut().zip(screen.indices.iter()) {
            let c = screen
                .palette
                .get(usize::from(i))
                .copied()
                .unwrap_or_default();
            *px = image::Rgb([c.r, c.g, c.b]);
        }
    }
    let mut out = Vec::new();
    crate::output::encode_png(&img, &mut out)?;
    Ok(out)
}

fn serve(shared: &Mutex<Shared>, rq: tiny_http::Request) {
    let path = format!(
        "/{}",
        rq.url()
            .split('?')
            .next()
            .unwrap_or("/")
            .trim_start_matches('/')
    );
    let (status, content_type, body): (u16, &str, Vec<u8>) = match path.as_str() {
        "/" | "/index.html" => (200, "text/html; charset=utf-8", PAGE.as_bytes().to_vec()),
        "/status.json" => {
            let s = shared.lock().map(|g| g.screen.clone()).unwrap_or_default();
            let json = format!(
                "{{\"version\":{},\"bytes\":{},\"commands\":{},\"queued\":{},\"pages\":{},\"xoffs\":{},\"done\":{}}}",
                s.version, s.bytes, s.commands, s.queued, s.pages, s.xoffs, s.done
            );
            (200, "application/json", json.into_bytes())
        }
        "/screen.png" => {
            let png = shared.lock().ok().and_then(|mut g| {
                if let Some((v, png)) = &g.png
                    && *v == g.screen.version
                {
                    return Some(Arc::clone(png));
                }
                let png = Arc::new(encode(&g.screen).ok()?);
                g.png = Some((g.screen.version, Arc::clone(&png)));
                Some(png)
            });
            match png {
                Some(p) => (200, "image/png", p.as_ref().clone()),
                None => (500, "text/plain", b"cannot encode the screen".to_vec()),
            }
        }
        _ => (404, "text/plain", b"not found".to_vec()),
    };
    let mut response = tiny_http::Response::from_data(body).with_status_code(status);
    for (k, v) in [
        ("Content-Type", content_type),
        ("Cache-Control", "no-store"),
    ] {
        if let Ok(h) = tiny_http::Header::from_bytes(k.as_bytes(), v.as_bytes()) {
            response.add_header(h);
        }
    }
    // A client that went away is no error of the terminal's.
    let _ = rq.respond(response);
}

impl LiveServer {
    /// Listen on `addr` (e.g. `127.0.0.1:8115`; port 0 picks a free one).
    pub fn start(addr: &str) -> anyhow::Result<Self> {
        let server = tiny_http::Server::http(addr)
            .map_err(|e| anyhow::anyhow!("{e}"))
            .with_context(|| format!("--http {addr}: cannot listen"))?;
        let url = match server.server_addr() {
            tiny_http::ListenAddr::IP(a) => format!("http://{a}/"),
            #[allow(unreachable_patterns)]
            _ => format!("http://{addr}/"),
        };
        let server = Arc::new(server);
        let shared = Arc::new(Mutex::new(Shared::default()));
        let (s, sh) = (Arc::clone(&server), Arc::clone(&shared));
        let thread = std::thread::spawn(move || {
            for rq in s.incoming_requests() {
                serve(&sh, rq);
            }
        });
        Ok(Self {
            shared,
            server,
            thread: Some(thread),
            url,
        })
    }

    /// Publish a new state of the screen.
    pub fn publish(&self, screen: LiveScreen) {
        if let Ok(mut g) = self.shared.lock() {
            g.screen = screen;
        }
    }
}

impl Drop for LiveServer {
    fn drop(&mut self) {
        self.server.unblock();
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
