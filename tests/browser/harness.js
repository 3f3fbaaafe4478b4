// A small, generic driver for one page in headless Chromium (puppeteer-core, no browser download).
//
// Usage: node harness.js JOB.json     (prints one JSON object on stdout)
//
// JOB: {
//   "executablePath": "/usr/bin/chromium",   // the installed browser
//   "url": "http://127.0.0.1:PORT/index.html",
//   "viewport": [800, 600],                   // optional
//   "timeout_ms": 60000,                      // optional, per step
//   "protocol_timeout_ms": 3600000,           // optional, the longest single evaluate
//   "steps": [                                // run in order; results collected by name
//     {"wait": "JS expression"},              // until it is truthy
//     {"upload": "#selector", "file": "/abs/path"},
//     {"click": "#selector"},                 // waits for it to be visible first
//     {"eval": "JS (async) function body", "name": "key"},   // return value -> results[key]
//     {"screenshot": "/abs/path.png"},
//     {"sleep_ms": 100}
//   ]
// }
// Output: {"ok": bool, "results": {...}, "console_errors": [...], "page_errors": [...],
//          "error": "message of the step that failed" (when ok is false), "step": index}
// Software WebGL (SwiftShader) is switched on, so WebGL pages run without a GPU.
const fs = require("fs");
const puppeteer = require("puppeteer-core");

async function main() {
  const job = JSON.parse(fs.readFileSync(process.argv[2], "utf8"));
  const timeout = job.timeout_ms || 60000;
  const out = { ok: false, results: {}, console_errors: [], page_errors: [] };
  const browser = await puppeteer.launch({
    executablePath: job.executablePath,
    headless: true,
    protocolTimeout: job.protocol_timeout_ms || 3600000,   // a long evaluate (a solver run)
    args: ["--no-sandbox", "--disable-dev-shm-usage", "--use-gl=angle", "--use-angle=swiftshader",
      "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist", "--no-first-run",
      "--disable-background-timer-throttling", "--disable-renderer-backgrounding"],
  });
  let index = -1;
  try {
    const page = await browser.newPage();
    const [w, h] = job.viewport || [800, 600];
    await page.setViewport({ width: w, height: h });
    page.setDefaultTimeout(timeout);
    page.on("console", (m) => { if (m.type() === "error") out.console_errors.push(m.text()); });
    page.on("pageerror", (e) => out.page_errors.push(String(e && e.message || e)));
    await page.goto(job.url, { waitUntil: "load", timeout });
    for (const step of job.steps || []) {
      index += 1;
      if (step.wait !== undefined) {
        await page.waitForFunction(step.wait, { timeout: step.timeout_ms || timeout, polling: 100 });
      } else if (step.upload !== undefined) {
        const input = await page.waitForSelector(step.upload);
        await input.uploadFile(step.file);
      } else if (step.click !== undefined) {
        const el = await page.waitForSelector(step.click, { visible: true });
        await el.click();
      } else if (step.eval !== undefined) {
        const value = await page.evaluate(`(async () => { ${step.eval} })()`);
        if (step.name) out.results[step.name] = value === undefined ? null : value;
      } else if (step.screenshot !== undefined) {
        await page.screenshot({ path: step.screenshot });
      } else if (step.sleep_ms !== undefined) {
        await new Promise((r) => setTimeout(r, step.sleep_ms));
      } else {
        throw new Error(`unknown step ${JSON.stringify(step)}`);
      }
    }
    out.ok = true;
  } catch (err) {
    out.error = String(err && err.message || err);
    out.step = index;
  } finally {
    await browser.close();
  }
  process.stdout.write(JSON.stringify(out) + "\n");
}

main().catch((err) => {
  process.stdout.write(JSON.stringify({ ok: false, error: String(err && err.message || err), results: {},
    console_errors: [], page_errors: [] }) + "\n");
  process.exit(0);
});
