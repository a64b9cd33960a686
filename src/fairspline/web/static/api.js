// fairspline editor: requests to the server's JSON API (fairspline.web.app).

// The library's spellings in a message, as the page's controls name them.  The one place the
// server's (library's) wording is mapped to GUI words: every error the page shows passes here.
const GUI_WORDS = [
  [/\bspace\s*=\s*['"](\w+)['"]/g, (_, v) => `${v} in the Space menu`],
  [/\bends\s*=\s*['"]([\w-]+)['"]/g, (_, v) => `${v} in the Ends menu`],
  [/\btolerance\s*=\s*([\w.+-]+)/g, (_, v) => `a tolerance of ${v}`],
  [/\bparametrization\s*=\s*['"](\w+)['"]/g, (_, v) => `${v} in the Knots menu`],
  [/\bradius_limit\b/g, () => "the radius limit"],
  [/\bmax_iterations\s*=\s*(\d+)/g, (_, v) => `${v} iterations (Max iterations)`],
  [/\bmax_iterations\b/g, () => "Max iterations"],
  [/\btarget_rtol\b/g, () => "the target tolerance"],
];

export function guiWords(text) {
  let out = String(text);
  for (const [re, to] of GUI_WORDS) out = out.replace(re, to);
  return out;
}

// The error of a failed answer: the server's one-line `detail`, else the status code.
async function failure(res) {
  let msg = `${res.status}`;
  try { msg = guiWords((await res.json()).detail || msg); } catch (e) { /* not JSON */ }
  const err = new Error(msg);
  err.status = res.status;
  return err;
}

export function post(path, body, signal) {
  return fetch(path, {
    method: "POST",
    headers: { "Content-Type": "application/json" },
    body: JSON.stringify(body),
    signal,
  });
}

// POST `body` as JSON to `path`; the answer's JSON, or an Error carrying the server's message.
export async function api(path, body) {
  const res = await post(path, body);
  if (!res.ok) throw await failure(res);
  return res.json();
}

// POST to an endpoint answering with server-sent events; onEvent(kind, payload) per event.
export async function streamEvents(path, body, signal, onEvent) {
  const res = await post(path, body, signal);
  if (!res.ok) throw await failure(res);
  const reader = res.body.getReader();
  const dec = new TextDecoder();
  let buf = "";
  for (;;) {
    const { value, done } = await reader.read();
    if (done) break;
    buf += dec.decode(value, { stream: true });
    let cut;
    while ((cut = buf.indexOf("\n\n")) >= 0) {
      const chunk = buf.slice(0, cut); buf = buf.slice(cut + 2);
      const ev = /^event: (.*)$/m.exec(chunk), data = /^data: (.*)$/m.exec(chunk);
      if (!ev || !data) continue;
      const payload = JSON.parse(data[1]);
      if (ev[1] === "error" && payload.detail) payload.detail = guiWords(payload.detail);
      onEvent(ev[1], payload);
    }
  }
}

// POST for a file download: the file's blob and the name the server gives it.
export async function download(path, body, fallbackName) {
  const res = await post(path, body);
  if (!res.ok) throw new Error(guiWords((await res.json()).detail || res.status));
  const cd = res.headers.get("Content-Disposition") || "";
  const name = (/filename="([^"]+)"/.exec(cd) || [])[1] || fallbackName;
  return { blob: await res.blob(), name };
}
