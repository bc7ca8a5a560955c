// The screenshot of docs/images/gallery-live.png: a page loaded in a
// running headless Chromium (over its DevTools protocol, port PORT) and
// captured once its live view said `GLAZE done`, scrolled to SECTION.
// Run (docs/authoring.md): node --experimental-websocket tests/tools/screenshot.mjs URL OUT.png PORT [SECTION]
const [,, url, out, port, section] = process.argv;
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
let targets;
for (let i = 0; i < 50; i++) { try { targets = await (await fetch(`http://127.0.0.1:${port}/json`)).json(); break; } catch { await sleep(200); } }
const page = targets.find((t) => t.type === 'page');
const ws = new WebSocket(page.webSocketDebuggerUrl);
await new Promise((r) => ws.onopen = r);
let id = 0; const pending = new Map(); let done = false;
ws.onmessage = (e) => { const m = JSON.parse(e.data);
  if (m.id && pending.has(m.id)) { pending.get(m.id)(m.result); pending.delete(m.id); }
  if (m.method === 'Runtime.consoleAPICalled' && m.params.args.some((a) => a.value === 'GLAZE done')) done = true; };
const send = (method, params = {}) => new Promise((r) => { const i = ++id; pending.set(i, r); ws.send(JSON.stringify({id: i, method, params})); });
await send('Runtime.enable');
await send('Page.enable');
await send('Page.navigate', {url});
for (let i = 0; i < 600 && !done; i++) await sleep(100);
if (section) await send('Runtime.evaluate', {expression: `document.getElementById('${section}').scrollIntoView(); window.scrollBy(0, -56)`});
await sleep(500);
const shot = await send('Page.captureScreenshot', {format: 'png'});
(await import('node:fs')).writeFileSync(out, Buffer.from(shot.data, 'base64'));
console.log('done', done);
process.exit(0);
