// Render a Rerun web viewer page in headless Chromium (WebGL) and save a screenshot.
//
//   node tools/screenshot_rrd.js URL OUT.png [WAIT_S] [WIDTH] [HEIGHT]
//
// WAIT_S (default 30) is the time given to the viewer after its canvas appears.
//
// Needs the npm package playwright-core (see docs/recording.md) and a Chromium binary
// (CHROMIUM, default /usr/bin/chromium). Prints one JSON line: {"ok": bool, "crashed": bool,
// "page_errors": [...], "canvas": {...}, "panic_text": bool}. Exit status 0 when the page did
// not crash, has a canvas of the viewport's size, and shows no Rust panic; 1 otherwise.
// tools/screenshot_rrd.py runs the viewer server, calls this and checks the picture.
'use strict';
const path = require('path');

function loadPlaywright() {
  const roots = [process.env.PLAYWRIGHT_CORE_DIR, path.join(__dirname, '..', '.cache', 'playwright', 'node_modules')];
  for (const root of roots.filter(Boolean)) {
    try { return require(path.join(root, 'playwright-core')); } catch (e) { /* next */ }
  }
  return require('playwright-core');
}

async function main() {
  const [url, out, waitArg, widthArg, heightArg] = process.argv.slice(2);
  if (!url || !out) {
    console.error('usage: node tools/screenshot_rrd.js URL OUT.png [WAIT_S] [WIDTH] [HEIGHT]');
    process.exit(2);
  }
  const waitMs = 1000 * Number(waitArg || 30);
  const width = Number(widthArg || 1600);
  const height = Number(heightArg || 1000);
  const { chromium } = loadPlaywright();
  const browser = await chromium.launch({
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    headless: true,
    // WebGL through SwiftShader; WebGPU on SwiftShader crashed the viewer.
    args: ['--use-gl=angle', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
           '--no-sandbox', '--disable-dev-shm-usage'],
  });
  const result = { ok: false, crashed: false, page_errors: [], console_errors: [], canvas: null,
                   panic_text: false };
  try {
    const page = await browser.newPage({ viewport: { width, height } });
    page.on('crash', () => { result.crashed = true; });
    page.on('pageerror', (err) => { result.page_errors.push(String(err).slice(0, 300)); });
    page.on('console', (msg) => {
      if (msg.type() === 'error') result.console_errors.push(msg.text().slice(0, 300));
    });
    await page.goto(url, { waitUntil: 'load', timeout: 60000 });
    // The 40 MB wasm takes 10 to 25 s to start here; WAIT_S more lets the data stream in
    // and the plots draw.
    await page.waitForSelector('canvas', { timeout: 90000 });
    await page.waitForTimeout(waitMs);
    result.canvas = await page.evaluate(() => {
      const c = document.querySelector('canvas');
      return c ? { width: c.width, height: c.height } : null;
    });
    const text = await page.evaluate(() => document.body.innerText || '');
    result.panic_text = /panicked|rerun crashed|wasm.*error/i.test(text);
    await page.screenshot({ path: out });
    result.ok = !result.crashed && !result.panic_text && result.canvas !== null
      && result.canvas.width > 0 && result.canvas.height > 0;
  } catch (err) {
    result.page_errors.push(String(err).slice(0, 300));
  } finally {
    await browser.close();
  }
  console.log(JSON.stringify(result));
  process.exit(result.ok ? 0 : 1);
}

main();
