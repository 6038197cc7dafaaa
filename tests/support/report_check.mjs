// Opens a hybridmap QA report in headless Chromium (Debian's /usr/bin/chromium driven by
// playwright-core) and prints JSON: console errors, network requests other than the page
// itself, which section ids are present, and where the screenshot went.
//   node report_check.mjs <report.html> <screenshot.png> <section id>...
import { chromium } from 'playwright-core';
import { pathToFileURL } from 'node:url';

const [, , page_path, shot, ...sections] = process.argv;
if (!page_path || !shot) {
  console.error('usage: node report_check.mjs <report.html> <screenshot.png> <section id>...');
  process.exit(2);
}
const url = pathToFileURL(page_path).href;
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
         '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});
const result = { console_errors: [], requests: [], sections: {}, screenshot: shot };
try {
  const page = await browser.newPage();
  page.on('console', (m) => { if (m.type() === 'error') result.console_errors.push(m.text()); });
  page.on('pageerror', (e) => result.console_errors.push(String(e)));
  page.on('request', (r) => {
    const u = r.url();
    if (u !== url && !u.startsWith('data:')) result.requests.push(u);
  });
  await page.goto(url, { waitUntil: 'load' });
  for (const id of sections) result.sections[id] = (await page.locator(`section#${id}`).count()) === 1;
  result.title = await page.title();
  await page.screenshot({ path: shot, fullPage: true });
} finally {
  await browser.close();
}
console.log(JSON.stringify(result));
