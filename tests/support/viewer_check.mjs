// Opens the report's 3D view (W/report/viewer.html) in headless Chromium (Debian's
// /usr/bin/chromium driven by playwright-core, WebGL through SwiftShader) and prints JSON:
// console errors, requests other than the page itself, whether the view came up, the pixels
// of a screenshot (sampled colours of the drawn pixels, background share), and picks.
//   node viewer_check.mjs <viewer.html> <screenshot.png> [x,y,z ...]
// Each x,y,z (map frame), or #k (the viewer's own k-th point, hmViewer.pointOf), is looked at,
// then clicked with the mouse: its pick (map and CRS coordinates, the panel's text) is reported;
// two or more give the panel's distance. Without points, the middle of the canvas is clicked.
import { chromium } from 'playwright-core';
import { pathToFileURL } from 'node:url';

const [, , page_path, shot, ...points] = process.argv;
if (!page_path || !shot) {
  console.error('usage: node viewer_check.mjs <viewer.html> <screenshot.png> [x,y,z ...]');
  process.exit(2);
}
const url = pathToFileURL(page_path).href;
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  args: ['--headless', '--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
         '--ignore-gpu-blocklist', '--disable-quic', '--no-first-run',
         '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});
const result = { console_errors: [], requests: [], screenshot: shot, picks: [] };
try {
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  page.on('console', (m) => { if (m.type() === 'error') result.console_errors.push(m.text()); });
  page.on('pageerror', (e) => result.console_errors.push(String(e)));
  page.on('request', (r) => {
    const u = r.url();
    if (u !== url && !u.startsWith('data:')) result.requests.push(u);
  });
  const t0 = Date.now();
  await page.goto(url, { waitUntil: 'load', timeout: 300000 });
  await page.waitForFunction(() => window.hmViewer && (window.hmViewer.ready || window.hmViewer.error),
                             null, { timeout: 300000, polling: 200 });
  result.open_s = (Date.now() - t0) / 1000;  // informative only (SwiftShader, shared machine)
  result.ready = await page.evaluate(() => window.hmViewer.ready);
  result.error = await page.evaluate(() => window.hmViewer.error);
  if (result.ready) {
    result.attributes = await page.evaluate(() => window.hmViewer.meta.map.attributes);
    result.frame = await page.evaluate(() => document.getElementById('hm-frame').textContent);
    result.legend = await page.evaluate(() => document.getElementById('hm-legend').textContent);
    await page.evaluate(() => window.hmViewer.render());
    const png = await page.screenshot({ path: shot });
    // The drawn pixels, right of the panel, decoded by the browser itself.
    const panel = await page.evaluate(() => {
      const r = document.getElementById('hm-panel').getBoundingClientRect();
      return Math.ceil(r.right);
    });
    result.pixels = await page.evaluate(async ([b64, x0]) => {
      const img = new Image();
      img.src = 'data:image/png;base64,' + b64;
      await img.decode();
      const c = document.createElement('canvas');
      c.width = img.width;
      c.height = img.height;
      const g = c.getContext('2d');
      g.drawImage(img, 0, 0);
      const d = g.getImageData(x0, 0, img.width - x0, img.height).data;
      let background = 0, total = 0;
      const samples = [];
      for (let i = 0; i < d.length; i += 4) {
        ++total;
        if (Math.abs(d[i] - 0x10) + Math.abs(d[i + 1] - 0x14) + Math.abs(d[i + 2] - 0x18) < 6) {
          ++background;
        } else if ((i / 4) % 7 === 0 && samples.length < 40000) {
          samples.push([d[i], d[i + 1], d[i + 2]]);
        }
      }
      return { total, background, samples };
    }, [png.toString('base64'), panel]);
    // The legend of every colour mode the map has (then back to the first).
    result.legends = await page.evaluate(() => {
      const out = {};
      const modes = window.hmViewer.meta.map.attributes;
      for (const m of modes) {
        window.hmViewer.setColour(m);
        out[m] = document.getElementById('hm-legend').textContent;
      }
      window.hmViewer.setColour(modes[0]);
      return out;
    });
    for (const arg of points.length ? points : [null]) {
      let s;
      if (arg) {
        // "#k": the viewer's own k-th point below the clipping height (hmViewer.pointOf).
        const p = arg.startsWith('#')
          ? await page.evaluate((k) => window.hmViewer.pointOf(k), Number(arg.slice(1)))
          : arg.split(',').map(Number);
        await page.evaluate((q) => window.hmViewer.lookAt(q, 3), p);
        s = await page.evaluate((q) => window.hmViewer.screenOf(q), p);
      } else {
        s = { x: 640 + (panel / 2), y: 400 };
      }
      await page.mouse.click(s.x, s.y);
      const pick = await page.evaluate(() => window.hmViewer.lastPick);
      result.picks.push({ target: arg, screen: s, pick });
      if (arg && arg.startsWith('#')) result.picks[result.picks.length - 1].point = await page.evaluate(
        (k) => window.hmViewer.pointOf(k), Number(arg.slice(1)));
    }
    result.pick_text = await page.evaluate(() => document.getElementById('hm-pick').textContent);
  }
} finally {
  await browser.close();
}
console.log(JSON.stringify(result));
