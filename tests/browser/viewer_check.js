// Opens a curvedfold viewer HTML file in chromium (puppeteer-core), collects console errors,
// screenshots the 3D canvas and the whole page, moves the frame slider to its end with the
// keyboard and screenshots again. Prints one JSON line: {errors, frames, shots}.
// usage: node viewer_check.js FILE.html OUTDIR   (CHROMIUM: the browser, default /usr/bin/chromium)
const path = require("path");
const puppeteer = require("puppeteer-core");

(async () => {
  const [file, outDir] = process.argv.slice(2);
  const browser = await puppeteer.launch({
    executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
    headless: true,
    args: ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
           "--disable-dev-shm-usage", "--no-first-run"],
  });
  const errors = [];
  const shots = [];
  try {
    const page = await browser.newPage();
    page.on("console", (m) => { if (m.type() === "error") errors.push("console: " + m.text()); });
    page.on("pageerror", (e) => errors.push("page: " + e.message));
    page.on("requestfailed", (r) => errors.push("request failed: " + r.url()));
    page.on("request", (r) => { if (!r.url().startsWith("file:") && !r.url().startsWith("data:")) errors.push("network: " + r.url()); });
    await page.setViewport({ width: 1400, height: 800 });
    await page.goto("file://" + path.resolve(file), { waitUntil: "load" });
    await page.waitForFunction("window.curvedfoldViewer !== undefined", { timeout: 30000 });
    const frames = await page.evaluate("window.curvedfoldViewer.frames");
    const canvas = await page.$("#view3d canvas");
    const pattern = await page.$("#pattern");
    const shoot = async (name) => {
      const p3 = path.join(outDir, name + "-3d.png");
      const p2 = path.join(outDir, name + "-2d.png");
      const pp = path.join(outDir, name + "-page.png");
      await canvas.screenshot({ path: p3 });
      await pattern.screenshot({ path: p2 });
      await page.screenshot({ path: pp });
      shots.push({ name, canvas: p3, pattern: p2, page: pp,
                   label: await page.$eval("#frame-label", (e) => e.textContent) });
    };
    await shoot("first");
    if (frames > 1) {
      await page.focus("#frame");
      await page.keyboard.press("End");
      await new Promise((r) => setTimeout(r, 300));
      await shoot("last");
    }
    // orbit: drag across the canvas
    const box = await canvas.boundingBox();
    await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
    await page.mouse.down();
    await page.mouse.move(box.x + box.width / 2 + 150, box.y + box.height / 2 + 40, { steps: 8 });
    await page.mouse.up();
    await new Promise((r) => setTimeout(r, 200));
    await shoot("orbited");
    console.log(JSON.stringify({ errors, frames, shots }));
  } finally {
    await browser.close();
  }
})().catch((e) => { console.log(JSON.stringify({ errors: ["harness: " + e.message], frames: 0, shots: [] })); process.exit(0); });
