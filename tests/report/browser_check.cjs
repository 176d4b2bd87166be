// Opens a report.html in headless Chromium through playwright-core and prints what it found, one
// "key=value" per line (read by test_browser.cpp). Usage:
//   node browser_check.cjs NODE_MODULES CHROMIUM REPORT_HTML SCREENSHOT_PNG PROFILE_DIR
// Console errors, uncaught page errors and failed loads are collected; every request that is not
// a file: URL is blocked and reported (the report must work offline).
'use strict';
const path = require('path');
const [, , modules, chromiumPath, report, screenshot, profile] = process.argv;
const { chromium } = require(path.join(modules, 'playwright-core'));

function out(key, value) {
  process.stdout.write(`${key}=${String(value).replace(/\n/g, ' ')}\n`);
}

(async () => {
  const errors = [];
  const blocked = [];
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: chromiumPath,
    headless: true,
    viewport: { width: 1280, height: 1800 },
    args: ['--no-sandbox', '--disable-gpu', '--disable-background-networking',
      '--disable-component-update', '--disable-sync', '--no-first-run',
      // WebGL in software for plotly's 3D scene (there is no GPU).
      '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
  });
  try {
    await context.route('**/*', (route) => {
      const url = route.request().url();
      if (url.startsWith('file:') || url.startsWith('data:') || url.startsWith('blob:')) return route.continue();
      blocked.push(url);
      return route.abort();
    });
    const page = context.pages()[0] || (await context.newPage());
    page.on('console', (m) => { if (m.type() === 'error') errors.push('console.error: ' + m.text()); });
    page.on('pageerror', (e) => errors.push('page error: ' + e.message));
    page.on('requestfailed', (r) => errors.push('failed load: ' + r.url()));
    await page.goto('file://' + path.resolve(report), { waitUntil: 'load', timeout: 90000 });
    // The page sets data-report to "ready" or "error" once its plots have rendered.
    await page.waitForFunction(() => document.documentElement.hasAttribute('data-report'), null,
      { timeout: 90000 });
    const s = await page.evaluate(() => {
      const imgs = Array.from(document.querySelectorAll('figure img'));
      const el = document.getElementById('plot3d');
      return {
        report: document.documentElement.getAttribute('data-report'),
        tables: document.querySelectorAll('table.tableI').length,
        table_rows: document.querySelectorAll('table.tableI tbody tr').length,
        plot3d: !!(el && el.classList.contains('js-plotly-plot')),
        webgl_canvas: !!(el && el.querySelector('.gl-container canvas')),
        traces3d: el && el.data ? el.data.length : 0,
        images: imgs.length,
        images_decoded: imgs.filter((i) => i.complete && i.naturalWidth > 0).length,
        status: document.getElementById('report-status').textContent,
      };
    });
    for (const [k, v] of Object.entries(s)) out(k, v);
    // Interaction: a drag on the scene rotates the camera.
    const eye = () => page.evaluate(() => JSON.stringify(document.getElementById('plot3d')._fullLayout.scene.camera.eye));
    await page.locator('#plot3d').scrollIntoViewIfNeeded();
    const box = await page.locator('#plot3d').boundingBox();
    const before = await eye();
    await page.mouse.move(box.x + box.width * 0.5, box.y + box.height * 0.5);
    await page.mouse.down();
    await page.mouse.move(box.x + box.width * 0.7, box.y + box.height * 0.45, { steps: 3 });
    await page.mouse.up();
    await page.waitForTimeout(300);
    out('rotated', before !== (await eye()));
    // Playback: the slider moves the vehicle (the glyph trace and the data-vehicle position),
    // and Play advances the frame.
    await page.locator('#pb-scene').scrollIntoViewIfNeeded();
    const pbState = () => page.evaluate(() => {
      const el = document.getElementById('pb-scene');
      const glyph = el && el.data ? el.data.find((t) => t.name === 'vehicle') : null;
      return JSON.stringify({ pos: el.getAttribute('data-vehicle'), frame: el.getAttribute('data-frame'),
        glyph: glyph ? [glyph.x[0], glyph.y[0], glyph.z[0]] : null,
        max: document.getElementById('pb-slider').max });
    });
    const pb0 = JSON.parse(await pbState());
    out('playback_frames', Number(pb0.max) + 1);
    out('playback_glyph', pb0.glyph !== null);
    await page.evaluate(() => {
      const s = document.getElementById('pb-slider');
      s.value = String(Math.floor(Number(s.max) / 2));
      s.dispatchEvent(new Event('input'));
    });
    await page.waitForTimeout(300);
    const pb1 = JSON.parse(await pbState());
    out('playback_slider_frame', pb1.frame);
    out('playback_moved', pb1.pos !== pb0.pos && pb1.pos !== null);
    out('playback_glyph_moved', JSON.stringify(pb1.glyph) !== JSON.stringify(pb0.glyph));
    // Sensed points: at the first frame whose scan hit something, the 'sensed points' trace
    // holds as many markers as the frame has hits (and the scene says so).
    const sensed = await page.evaluate(() => {
      const pb = JSON.parse(document.getElementById('awquad-data').textContent).playback;
      const sel = Number(document.getElementById('pb-case').value);
      const c = pb ? pb.cases[sel] : null;
      if (!c) return JSON.stringify({ frame: -1 });
      const k = c.s.findIndex((s) => s.length > 0);
      if (k < 0) return JSON.stringify({ frame: -1 });
      window.awquadPlayback.setFrame(k);
      const el = document.getElementById('pb-scene');
      const tr = el.data ? el.data.find((t) => t.name === 'sensed points') : null;
      const res = JSON.stringify({ frame: k, hits: c.s[k].length / 3, drawn: tr ? tr.x.length : -1,
        attr: Number(el.getAttribute('data-sensed')) });
      window.awquadPlayback.setFrame(Number(document.getElementById('pb-slider').max) >> 1);
      return res;
    });
    const sp = JSON.parse(sensed);
    out('playback_sensed_frame', sp.frame);
    out('playback_sensed_drawn', sp.frame >= 0 && sp.hits > 0 && sp.drawn === sp.hits && sp.attr === sp.hits);
    // A pointer click on Play, as a user gives it (Playwright refuses to click when another
    // element, e.g. the 3D canvas, lies over the button, and the check then fails).
    // The button's label is read by a listener added after the page's own, so it runs right
    // after the page's handler in the same dispatch: on a slow machine the first animation
    // frames can otherwise play the short run to its end (label back to Play) before a later
    // read.
    await page.evaluate(() => {
      const b = document.getElementById('pb-play');
      b.addEventListener('click', () => { window.awquadLabelAfterClick = b.textContent; }, { once: true });
    });
    await page.locator('#pb-play').click({ timeout: 10000 });
    out('playback_button_after_click', await page.evaluate(() => window.awquadLabelAfterClick));
    // Software WebGL on a loaded machine can take long per frame: wait for the frame to move.
    await page.waitForFunction((f) => Number(document.getElementById('pb-scene').getAttribute('data-frame')) > f,
      Number(pb1.frame), { timeout: 20000 }).catch(() => {});
    const pb2 = JSON.parse(await pbState());
    // Pause, unless the short run has already played to its end (then Play would restart it).
    if ((await page.locator('#pb-play').textContent()) === 'Pause') await page.locator('#pb-play').click({ timeout: 10000 });
    out('playback_played', Number(pb2.frame) > Number(pb1.frame));
    await page.locator('#playback').screenshot({ path: screenshot.replace(/\.png$/, '_playback.png') });
    await page.evaluate(() => window.scrollTo(0, 0));
    await page.screenshot({ path: screenshot });
    out('screenshot', screenshot);
  } catch (e) {
    errors.push('check failed: ' + (e && e.message ? e.message : e));
  } finally {
    await context.close();
  }
  out('errors', errors.length);
  errors.forEach((e) => out('error', e));
  out('blocked', blocked.length);
  blocked.forEach((u) => out('blocked_url', u));
})();
