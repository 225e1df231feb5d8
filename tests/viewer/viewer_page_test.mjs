// Opens generated viewer.html pages in headless Chromium (Playwright + Debian's chromium) and checks
// what a user would see: the scene's size, playback that advances, a 3D view that is not blank,
// and the highlight of a pair of dancers that are too close.
// Usage: node viewer_page_test.mjs --troupe BIN --fixture BIN --work DIR
// Exits 77 (ctest's SKIP_RETURN_CODE) when Chromium is not installed.
import { execFileSync } from 'node:child_process';
import { cpSync, rmSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

import { check, collectErrors, parseArgs, runTest, withChromium } from '../common/chromium.mjs';

// Generation outputs written by the fixture, then viewer.html written by `troupe view`, as users get it.
function prepareOutputs(args) {
  rmSync(args.work, { recursive: true, force: true });
  execFileSync(args.fixture, [args.work], { stdio: 'inherit' });
  const pages = {};
  // An edited dance: the circles with a report.json saying `troupe edit` regenerated dancer 2's
  // frames 30 to 60.
  cpSync(path.join(args.work, 'circles'), path.join(args.work, 'edited'), { recursive: true });
  writeFileSync(path.join(args.work, 'edited', 'report.json'),
    JSON.stringify({ edits: [{ dancers: [1], regenerated_frames: [30, 60] }] }));
  for (const name of ['circles', 'close', 'edited']) {
    const dir = path.join(args.work, name);
    const command = ['--quiet', 'view', dir, '--no-open', '--rebuild'];
    const url = execFileSync(args.troupe, command, { encoding: 'utf8' }).trim();
    const expected = pathToFileURL(path.join(dir, 'viewer.html')).href;
    check(url === expected, `troupe view prints the page's file:// URL (${name})`);
    pages[name] = url;
  }
  return pages;
}

async function openPage(browser, url) {
  const page = await browser.newPage({ viewport: { width: 1000, height: 700 } });
  const errors = collectErrors(page);
  await page.goto(url);
  await page.waitForFunction(() => window.troupeViewer !== undefined, null, { timeout: 15000 });
  return { page, errors };
}

// Mean and variance of the grey levels of a PNG, measured by the browser's own decoder.
async function imageStatistics(browser, png) {
  const page = await browser.newPage();
  const stats = await page.evaluate(async (dataUrl) => {
    const image = new Image();
    image.src = dataUrl;
    await image.decode();
    const canvas = document.createElement('canvas');
    [canvas.width, canvas.height] = [image.width, image.height];
    const g = canvas.getContext('2d');
    g.drawImage(image, 0, 0);
    const { data } = g.getImageData(0, 0, image.width, image.height);
    let sum = 0, sumSquares = 0;
    for (let i = 0; i < data.length; i += 4) {
      const grey = (data[i] + data[i + 1] + data[i + 2]) / 3;
      sum += grey;
      sumSquares += grey * grey;
    }
    const n = data.length / 4;
    return { mean: sum / n, variance: sumSquares / n - (sum / n) ** 2 };
  }, `data:image/png;base64,${png.toString('base64')}`);
  await page.close();
  return stats;
}

async function testCircles(browser, url) {
  const { page, errors } = await openPage(browser, url);
  const viewer = await page.evaluate(() => ({ ...window.troupeViewer }));
  check(viewer.dancers === 3 && viewer.frames === 90,
    `page reports 3 dancers and 90 frames (got ${viewer.dancers}, ${viewer.frames})`);
  check(viewer.webgl, 'the 3D view has WebGL');
  check(viewer.frame === 0 && !viewer.playing, 'the page starts paused at frame 0');
  await page.click('#play');  // a click is a user gesture, so the music may play
  await page.waitForFunction(() => window.troupeViewer.frame > 5, null, { timeout: 10000 });
  const first = await page.evaluate(() => window.troupeViewer.frame);
  // Wait for the next frame rather than a fixed time: on a loaded CI machine the music clock
  // may not move for a few hundred milliseconds.
  await page.waitForFunction((f) => window.troupeViewer.frame > f, first, { timeout: 10000 }).catch(() => {});
  const second = await page.evaluate(() => window.troupeViewer.frame);
  const clock = await page.evaluate(() => window.troupeViewer.clock);
  check(second > first, `frames advance while playing (${first} -> ${second}, clock: ${clock})`);
  const readout = await page.textContent('#frame-readout');
  check(/^frame \d+ \/ 90$/.test(readout), `the frame counter is shown ("${readout}")`);

  await page.click('#play');  // pause, then scrub to a frame and look at it without the panels
  await page.evaluate(() => window.troupeViewer.seekFrame(45));
  await page.waitForFunction(() => window.troupeViewer.frame === 45);
  await page.evaluate(() => document.querySelectorAll('.panel').forEach((p) => { p.style.visibility = 'hidden'; }));
  await page.waitForTimeout(200);
  const stats = await imageStatistics(browser, await page.screenshot());
  check(stats.variance > 20, `the 3D view is not blank (grey variance ${stats.variance.toFixed(1)})`);
  check(errors.length === 0, `no page errors (${errors.join('; ')})`);
  await page.close();
}

async function testClosePair(browser, url) {
  const { page, errors } = await openPage(browser, url);
  await page.waitForFunction(() => window.troupeViewer.closePairs.length > 0, null, { timeout: 5000 });
  const pairs = await page.evaluate(() => window.troupeViewer.closePairs);
  check(pairs.length === 1 && pairs[0].a === 0 && pairs[0].b === 1 && Math.abs(pairs[0].distance - 0.3) < 0.02,
    `dancers 1 and 2 are flagged 0.3 m apart (${JSON.stringify(pairs)})`);
  check((await page.textContent('#close-pairs')).includes('1\u20132'), 'the close pair is listed on the page');
  const redOnMap = await page.evaluate(() => {
    const canvas = document.getElementById('floor-map');
    const { data } = canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height);
    let red = 0;
    for (let i = 0; i < data.length; i += 4) if (data[i] > 220 && data[i + 1] < 90 && data[i + 2] < 90) ++red;
    return red;
  });
  check(redOnMap > 20, `the floor map links the pair in red (${redOnMap} red pixels)`);
  check(errors.length === 0, `no page errors (${errors.join('; ')})`);
  await page.close();
}

async function testEditedSpans(browser, url) {
  const { page, errors } = await openPage(browser, url);
  const marks = await page.$$eval('.edit-span', (spans) => spans.map((s) => [s.style.left, s.style.width]));
  check(marks.length === 1 && marks[0][0].startsWith('33.3') && marks[0][1].startsWith('33.3'),
    `the regenerated span is marked over a third of the scrub line (${JSON.stringify(marks)})`);
  await page.evaluate(() => window.troupeViewer.seekFrame(45));
  await page.waitForFunction(() => document.getElementById('edit-note').textContent !== '');
  check((await page.textContent('#edit-note')).includes('dancer 2'), 'inside the span the page names the edit');
  await page.evaluate(() => window.troupeViewer.seekFrame(75));
  await page.waitForFunction(() => document.getElementById('edit-note').textContent === '');
  check(errors.length === 0, `no page errors (${errors.join('; ')})`);
  await page.close();
}

async function main() {
  const args = parseArgs(process.argv.slice(2), ['troupe', 'fixture', 'work']);
  // SwiftShader gives WebGL without a GPU; autoplay lets the music start from a scripted click.
  const flags = [
    '--enable-unsafe-swiftshader', '--use-angle=swiftshader', '--autoplay-policy=no-user-gesture-required'];
  return withChromium(flags, async (browser) => {
    const pages = prepareOutputs(args);
    await testCircles(browser, pages.circles);
    await testClosePair(browser, pages.close);
    await testEditedSpans(browser, pages.edited);
  });
}

runTest(main);
