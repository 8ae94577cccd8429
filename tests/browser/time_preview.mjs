// How long a preview page takes to be ready in Chromium: `goto` until
// `window.robotcView.ready` (issue 25's bound is 5 s for 10 000 statements).
// Usage: node tests/browser/time_preview.mjs PAGE.html [runs]
import { chromium } from 'playwright-core';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

const file = path.resolve(process.argv[2]);
const runs = Number(process.argv[3] || 3);
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--no-first-run'],
});
const times = [];
for (let i = 0; i < runs; i++) {
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  const t0 = Date.now();
  await page.goto(pathToFileURL(file).href, { timeout: 120000 });
  await page.waitForFunction(() => window.robotcView && window.robotcView.ready, null,
    { timeout: 120000, polling: 20 });
  times.push((Date.now() - t0) / 1000);
  if (errors.length) console.log('errors:', errors.slice(0, 3));
  await page.close();
}
console.log(`ready after ${times.map((t) => t.toFixed(2)).join(' / ')} s`);
await browser.close();
