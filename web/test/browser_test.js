#!/usr/bin/env node
/* browser_test.js -- the somac explorer in a real headless Chromium
 * (puppeteer-core driving the system chromium).
 *
 *   node browser_test.js --somac BUILD/somac --dist web/dist [--chromium PATH] [--bench]
 *
 * Checks, each against the native somac CLI run here (an independent
 * build of the same library):
 *   1. the page loads and the library reports ready;
 *   2. Table I in the page equals `somac design`'s text table digit for
 *      digit, and `somac design --json` (every k_b, theta*, alpha*, p_t as
 *      doubles) within 1e-13 relative, reporting the ulps (see
 *      compareTable1 for why not bit for bit);
 *   3. dragging the theta slider with the mouse changes the drawn shape, and
 *      the new shape matches `somac shape --theta X --json`;
 *      a shape with no equilibrium shows the CLI's message and no shape;
 *      a coil pair drawn over it has B = |B| u(theta) at its centre;
 *   4. an impossible design (d_p inside the catheter's advance) shows the
 *      library's message -- the CLI's -- and no advancement is drawn;
 *   5. a saved INI (the real download) reloads through the file input to the
 *      same design and the same Table I, and the CLI reads it to the same
 *      Table I; SVG, PNG and JSON export download whole files, and the
 *      exported advancement equals the CLI's;
 *   6. `somac explore FILE --set ...` writes a page that opens with that
 *      design (Table I equals the CLI's for the same FILE and --set), and
 *      with --serve the same page over http://127.0.0.1.
 * --bench: instead, times in the page (performance.now()): slider moves
 * and design edits to the redrawn SVG (see bench()).
 * Exit 0 when every check passes, 1 otherwise. */
'use strict';
const fs = require('fs');
const os = require('os');
const path = require('path');
const {execFileSync, spawnSync} = require('child_process');
const puppeteer = require('puppeteer-core');

const args = {chromium: '/usr/bin/chromium'};
for (let i = 2; i < process.argv.length; i++) {
    const a = process.argv[i];
    if (a === '--bench') args.bench = true;
    else if (a.startsWith('--')) args[a.slice(2)] = process.argv[++i];
}
if (!args.somac || !args.dist) {
    console.error('usage: browser_test.js --somac BUILD/somac --dist web/dist [--chromium PATH] [--bench]');
    process.exit(2);
}
const somac = path.resolve(args.somac), dist = path.resolve(args.dist);
const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'somac-web-test-'));
let failures = 0;

function check(ok, what, detail) {
    console.log((ok ? 'ok   ' : 'FAIL ') + what + (ok || !detail ? '' : ': ' + detail));
    if (!ok) failures++;
}

function cliJson(argv) {
    return JSON.parse(execFileSync(somac, argv, {encoding: 'utf8'}));
}

/* Table I of the page: the full-precision values behind each cell. */
async function pageTable1(page) {
    return page.evaluate(() => {
        const rows = [...document.querySelectorAll('#table1 tbody tr')];
        return {
            kb: rows.map((r) => Number(r.querySelector('.kb').dataset.si)),
            kbText: rows.map((r) => r.querySelector('.kb').textContent),
            theta: rows.slice(1).map((r) => Number(r.querySelector('.theta').dataset.si)),
            thetaText: rows.slice(1).map((r) => r.querySelector('.theta').textContent),
            alpha: rows.slice(1).map((r) => r.querySelector('.alpha').dataset.si.split(' ').map(Number)),
            alphaText: rows.slice(1).map((r) => r.querySelector('.alpha').textContent),
            target: document.getElementById('target').dataset.si.split(' ').map(Number),
        };
    });
}

function sameDoubles(a, b) {
    return Array.isArray(a) && Array.isArray(b) && a.length === b.length &&
        a.every((x, i) => Array.isArray(x) ? sameDoubles(x, b[i]) : x === b[i]);
}

function firstDiff(a, b) {
    return JSON.stringify(a).slice(0, 200) + ' vs ' + JSON.stringify(b).slice(0, 200);
}

/* Distance in units in the last place between two doubles. */
function ulps(a, b) {
    const f = new Float64Array([a, b]), i = new BigInt64Array(f.buffer);
    const o = (x) => (x < 0n ? -0x8000000000000000n - x : x);
    const d = o(i[0]) - o(i[1]);
    return Number(d < 0n ? -d : d);
}

function flat(a) {
    return a.flat(Infinity);
}

/* The page's doubles against the native CLI's.  Bit-identical is not
 * possible: on an FMA-capable x86-64 CPU glibc runs its FMA variants of
 * sin, cos and atan2 (chosen per CPU at run time), while the wasm build has
 * musl's libm, so single results differ in the last bit and the solver's
 * root by a few ulps.  Asserted: every value equal within 1e-13 relative
 * (~450 ulps; the solver converges to a residual of 1e-12 rad) and every
 * printed digit equal (checked separately); the ulps are reported. */
function compareTable1(t, cli, label) {
    for (const key of ['kb', 'theta', 'alpha', 'target']) {
        const a = flat(t[key]), b = flat(cli[key]);
        let worst = 0, rel = 0, exact = 0;
        const ok = a.length === b.length && a.every((x, i) => {
            worst = Math.max(worst, ulps(x, b[i]));
            exact += x === b[i];
            rel = Math.max(rel, Math.abs(x - b[i]) / Math.max(Math.abs(b[i]), 1e-300));
            return Math.abs(x - b[i]) <= 1e-13 * Math.abs(b[i]);
        });
        check(ok, label + ': ' + key + ' equals the CLI\'s JSON within 1e-13 relative (' + exact + '/' +
              b.length + ' bit-identical, worst ' + worst + ' ulp, ' + rel.toExponential(1) + ')',
              firstDiff(t[key], cli[key]));
    }
}

async function open(browser, url) {
    const page = await browser.newPage();
    await page.setViewport({width: 1400, height: 1500});
    const errors = [];
    page.on('pageerror', (e) => errors.push(e.message));
    await page.goto(url);
    await page.waitForFunction(() => document.body.dataset.ready, {timeout: 20000});
    page.somacErrors = errors;
    return page;
}

const shapePoints = (page) => page.$eval('#shape-svg .centerline', (e) => e.getAttribute('points'));

async function main() {
    const browser = await puppeteer.launch({
        executablePath: args.chromium,
        headless: true,
        userDataDir: path.join(tmp, 'profile'),
        args: ['--no-sandbox', '--disable-gpu', '--disable-background-networking',
               '--disable-component-update', '--disable-sync', '--no-first-run',
               '--allow-file-access-from-files'],
    });
    try {
        const url = 'file://' + dist + '/index.html';
        const page = await open(browser, url);
        if (args.bench)
            return await bench(page);

        /* 1. loads */
        const ready = await page.evaluate(() => document.body.dataset.ready);
        check(ready === '1' && page.somacErrors.length === 0, 'the page loads and the library is ready',
              'ready=' + ready + ' ' + page.somacErrors.join('; '));

        /* 2. Table I */
        const cli = cliJson(['design', '--json']);
        const t = await pageTable1(page);
        compareTable1(t, cli, 'Table I');
        const text = execFileSync(somac, ['design'], {encoding: 'utf8'}).split('\n')
            .map((l) => l.trim().split(/\s+/)).filter((w) => /^\d+$/.test(w[0]) && w.length >= 2);
        const kbText = text.map((w) => w[1]);
        check(sameDoubles(t.kbText, kbText), 'Table I: printed k_b digits equal `somac design`', firstDiff(t.kbText, kbText));
        const thText = text.slice(1).map((w) => w[2]);
        check(sameDoubles(t.thetaText, thText), 'Table I: printed theta* digits equal `somac design`', firstDiff(t.thetaText, thText));
        const alText = text.slice(1).map((w) => w.slice(3).join(' '));
        check(sameDoubles(t.alphaText, alText), 'Table I: printed alpha* digits equal `somac design`', firstDiff(t.alphaText, alText));

        /* 3. drag theta */
        const before = await shapePoints(page);
        const theta0 = await page.$eval('#theta', (e) => +e.value);
        const slider = await page.$('#theta');
        await slider.scrollIntoView();
        const box = await slider.boundingBox();
        const xOf = (deg) => box.x + 8 + (box.width - 16) * (deg + 180) / 360;
        await page.mouse.move(xOf(theta0), box.y + box.height / 2);
        await page.mouse.down();
        for (let k = 1; k <= 10; k++)
            await page.mouse.move(xOf(theta0) - k * (box.width / 40), box.y + box.height / 2);
        await page.mouse.up();
        const theta1 = await page.$eval('#theta', (e) => +e.value);
        const after = await shapePoints(page);
        check(theta1 < theta0 - 10, 'dragging moves the theta slider', theta0 + ' -> ' + theta1);
        check(before && after && before !== after, 'dragging theta changes the drawn shape');
        const shown = await page.evaluate(() => window.somacExplorer.last.shape);
        const native = cliJson(['shape', '--theta', theta1 + 'deg', '--free', '6', '--json']);
        const dev = Math.max(...native.alpha.map((a, i) => Math.abs(a - shown.alpha[i])));
        check(shown.status === 'ok' && dev < 1e-12, 'the dragged shape equals `somac shape --theta ' + theta1 +
              'deg` (max |d alpha| ' + dev.toExponential(1) + ' rad)', JSON.stringify(shown).slice(0, 200));
        const tableRows = await page.$$eval('#shape-table tbody tr', (r) => r.length);
        check(tableRows === 6, 'the spring angles and torques are listed per spring', tableRows + ' rows');

        /* 3a. a forward solve with no equilibrium (t = 1 folds past ~165 deg):
         * the library's message, the CLI's, and no shape */
        const fold = spawnSync(somac, ['shape', '--theta', '175deg', '--free', '1'], {encoding: 'utf8'});
        const foldMsg = fold.stderr.trim().replace(/^somac: shape: /, '');
        await page.evaluate(() => {
            const f = document.getElementById('free'), t = document.getElementById('theta');
            f.value = '1';
            t.value = '175';
            t.dispatchEvent(new Event('input'));
        });
        const foldErr = await page.$eval('#shape-error', (e) => (e.hidden ? '' : e.textContent));
        const foldLines = await page.$$eval('#shape-svg .centerline', (l) => l.length);
        check(fold.status === 4 && foldErr === 'solver did not converge: ' + foldMsg && foldLines === 0,
              'a shape with no equilibrium shows the library\'s message (the CLI\'s) and no shape',
              JSON.stringify(foldErr) + ' vs ' + JSON.stringify(foldMsg) + ', lines ' + foldLines);
        await page.evaluate((v) => {
            const f = document.getElementById('free'), t = document.getElementById('theta');
            f.value = '6';
            t.value = String(v);
            t.dispatchEvent(new Event('input'));
        }, theta1);

        /* 3b. a field source drawn over the shape: the coil pair is scaled so
         * that B at its centre (the grid's middle point, the origin) is
         * |B| u(theta) = 40 mT (-sin theta, cos theta) */
        await page.select('#source', 'coil pair');
        const fld = await page.evaluate(() => window.somacExplorer.last.field);
        const arrows = await page.$$eval('#shape-svg .field line', (l) => l.length);
        const th = theta1 * Math.PI / 180, mid = fld.B[7 * 15 + 7];
        const fdev = Math.hypot(mid[0] + 0.04 * Math.sin(th), mid[1] - 0.04 * Math.cos(th));
        check(fld.status === 'ok' && arrows > 100 && fdev < 1e-12,
              'the coil pair is drawn, B at its centre is |B| u(theta) (|dB| ' + fdev.toExponential(1) + ' T)',
              JSON.stringify(mid) + ' arrows=' + arrows);
        await page.select('#source', 'none');

        /* 4. impossible design */
        const res = spawnSync(somac, ['design', '--set', 'lumen.distance=5mm'], {encoding: 'utf8'});
        const cliMsg = res.stderr.trim().replace(/^somac: design: /, '');
        await page.$eval('#key-lumen\\.distance', (e) => { e.value = ''; });
        await page.type('#key-lumen\\.distance', '5');
        await page.keyboard.press('Enter');
        const t1err = await page.$eval('#table1-error', (e) => (e.hidden ? '' : e.textContent));
        const advErr = await page.$eval('#advance-error', (e) => (e.hidden ? '' : e.textContent));
        const pivots = await page.$$eval('#advance-svg .pivot', (p) => p.length);
        const rows = await page.$$eval('#table1 tbody tr', (r) => r.length);
        check(res.status === 5 && cliMsg.length > 20, 'the CLI refuses d_p = 5 mm as impossible (exit 5)', res.stderr);
        check(t1err.endsWith(cliMsg) && t1err.startsWith('impossible design'),
              'Table I shows the library\'s message for the impossible design', JSON.stringify(t1err) + ' vs ' + JSON.stringify(cliMsg));
        check(advErr.endsWith(cliMsg) && pivots === 0 && rows === 0,
              'the advancement shows the message and draws no states', advErr + ' pivots=' + pivots);
        await page.click('#reset');

        /* 4b. a refused value: the library's message (the CLI's for --set),
         * and the design stays as it was before the edit */
        const beta = spawnSync(somac, ['design', '--set', 'field.beta=95deg'], {encoding: 'utf8'});
        const betaMsg = beta.stderr.trim().replace(/^somac: --set /, '');
        await page.$eval('#key-field\\.beta', (e) => { e.value = ''; });
        await page.type('#key-field\\.beta', '95');
        await page.keyboard.press('Enter');
        const betaErr = await page.$eval('#design-error', (e) => (e.hidden ? '' : e.textContent));
        const betaNow = await page.evaluate(() => window.somacExplorer.lib.keys().find((k) => k.name === 'beta').value);
        check(beta.status === 3 && betaErr === 'invalid argument: ' + betaMsg && betaNow === 20 * Math.PI / 180,
              'a refused value shows the library\'s message and keeps the design',
              JSON.stringify(betaErr) + ' vs ' + JSON.stringify(betaMsg) + ', beta ' + betaNow);
        await page.click('#reset');

        /* 5. save INI, reload */
        const cdp = await page.target().createCDPSession();
        const dl = path.join(tmp, 'downloads');
        fs.mkdirSync(dl);
        await cdp.send('Browser.setDownloadBehavior', {behavior: 'allow', downloadPath: dl});
        for (const [key, v] of [['field.strength', '37.5'], ['field.beta', '25'], ['magnet.length', '2.2'],
                                ['spring.segments', '5'], ['lumen.distance', '90']]) {
            await page.$eval('#key-' + key.replace('.', '\\.'), (e) => { e.value = ''; });
            await page.type('#key-' + key.replace('.', '\\.'), v);
            await page.keyboard.press('Enter');
        }
        const stiff = '40, 125, 170, 195, 210';
        await page.$eval('#key-spring\\.stiffness', (e) => { e.value = ''; });
        await page.type('#key-spring\\.stiffness', stiff);
        await page.keyboard.press('Enter');
        const designErr = await page.$eval('#design-error', (e) => (e.hidden ? '' : e.textContent));
        check(designErr === '', 'edited keys are accepted', designErr);
        const keysBefore = await page.evaluate(() => window.somacExplorer.lib.keys());
        const tBefore = await pageTable1(page);
        await page.click('#save-ini');
        let saved = null;
        for (let i = 0; i < 100 && !saved; i++) {
            await new Promise((r) => setTimeout(r, 50));
            saved = fs.readdirSync(dl).find((f) => f.endsWith('.ini'));
        }
        check(!!saved, 'Save INI downloads a design file', fs.readdirSync(dl).join(','));
        if (saved) {
            const file = path.join(dl, saved);
            await page.click('#reset');
            const keysReset = await page.evaluate(() => window.somacExplorer.lib.keys());
            check(JSON.stringify(keysReset) !== JSON.stringify(keysBefore), 'reset changes the design');
            const input = await page.$('#load-ini');
            await input.uploadFile(file);
            await page.waitForFunction(() => /loaded/.test(document.getElementById('status').textContent), {timeout: 5000});
            const keysAfter = await page.evaluate(() => window.somacExplorer.lib.keys());
            check(JSON.stringify(keysAfter) === JSON.stringify(keysBefore),
                  'the saved INI reloads to the same design (every key, every digit)',
                  firstDiff(keysAfter.map((k) => k.value), keysBefore.map((k) => k.value)));
            const tAfter = await pageTable1(page);
            check(sameDoubles(tAfter.kb, tBefore.kb) && sameDoubles(tAfter.alpha, tBefore.alpha),
                  'the reloaded design gives the same Table I');
            const cliSaved = cliJson(['design', file, '--json']);
            compareTable1(tAfter, cliSaved, 'saved INI read by the CLI');
        }

        /* 5b. exports: SVG, PNG and JSON of the advancement */
        const waitFile = async (re) => {
            for (let i = 0; i < 100; i++) {
                const f = fs.readdirSync(dl).find((n) => re.test(n) && !n.endsWith('.crdownload'));
                if (f) return path.join(dl, f);
                await new Promise((r) => setTimeout(r, 50));
            }
            return null;
        };
        await page.click('#advance-panel [data-svg]');
        await page.click('#advance-panel [data-png]');
        await page.click('#advance-panel [data-json]');
        const fsvg = await waitFile(/^advance.*\.svg$/), fpng = await waitFile(/^advance.*\.png$/),
            fjson = await waitFile(/^advance.*\.json$/);
        const svgText = fsvg ? fs.readFileSync(fsvg, 'utf8') : '';
        check(/^<\?xml/.test(svgText) && /<\/svg>\s*$/.test(svgText) && (svgText.match(/class="pivot"/g) || []).length === 4,
              'SVG export: a whole SVG with the 4 pivots of N = 5', svgText.slice(0, 80));
        const png = fpng ? fs.readFileSync(fpng) : Buffer.alloc(0);
        check(png.length > 1000 && png.slice(1, 4).toString() === 'PNG' && png.slice(-8, -4).toString() === 'IEND',
              'PNG export: a whole PNG', png.length + ' bytes');
        const exported = fjson ? JSON.parse(fs.readFileSync(fjson, 'utf8')) : null;
        const shownAdv = await page.evaluate(() => window.somacExplorer.last.advance);
        check(exported && JSON.stringify(exported) === JSON.stringify(shownAdv) && exported.status === 'ok',
              'JSON export: the advancement shown');
        const nativeAdv = cliJson(['advance', path.join(dl, saved), '--gamma', (await page.$eval('#gamma', (e) => e.value)) + 'deg', '--json']);
        const sdev = Math.abs(nativeAdv.sigma - exported.sigma) / nativeAdv.sigma;
        check(sdev < 1e-12, 'the exported sigma equals `somac advance --json` (' + sdev.toExponential(1) + ' relative)');
        await page.close();

        /* 6. somac explore */
        const out = path.join(tmp, 'explore');
        const so = path.resolve(__dirname, '../../data/so-mac.ini');
        const printed = execFileSync(somac, ['explore', so, '--set', 'field.strength=35mT', '--out', out],
                                     {encoding: 'utf8', env: Object.assign({}, process.env, {SOMAC_WEB_DIR: dist})}).trim();
        check(printed === 'file://' + out + '/index.html', 'somac explore prints the page\'s file:// URL', printed);
        const p2 = await open(browser, printed);
        const cli35 = cliJson(['design', so, '--set', 'field.strength=35mT', '--json']);
        compareTable1(await pageTable1(p2), cli35, 'somac explore FILE --set field.strength=35mT');
        const name = await p2.$eval('#design-name', (e) => e.textContent);
        check(name === '(so-mac.ini)', 'the explore page names the design file', name);
        check(p2.somacErrors.length === 0, 'no script errors', p2.somacErrors.join('; '));

        /* 6b. --serve: the same page over http on 127.0.0.1 */
        const {spawn} = require('child_process');
        const srv = spawn(somac, ['explore', so, '--out', path.join(tmp, 'served'), '--serve'],
                          {env: Object.assign({}, process.env, {SOMAC_WEB_DIR: dist}), stdio: ['ignore', 'pipe', 'pipe']});
        try {
            const served = await new Promise((res, rej) => {
                let buf = '';
                srv.stdout.on('data', (d) => { buf += d; if (buf.includes('\n')) res(buf.trim()); });
                srv.on('exit', (code) => rej(new Error('explore --serve exited ' + code)));
                setTimeout(() => rej(new Error('explore --serve printed no URL')), 10000);
            });
            check(/^http:\/\/127\.0\.0\.1:\d+\/index\.html$/.test(served), 'explore --serve prints a 127.0.0.1 URL', served);
            const p3 = await open(browser, served);
            compareTable1(await pageTable1(p3), cliJson(['design', so, '--json']), 'served page');
            const res404 = await p3.evaluate(async (u) => (await fetch(u.replace('index.html', '..%2Fetc%2Fpasswd'))).status, served);
            check(res404 === 404, 'the server refuses names outside the page', String(res404));
        } finally {
            srv.kill('SIGTERM');
        }
    } finally {
        await browser.close();
        fs.rmSync(tmp, {recursive: true, force: true});
    }
    console.log(failures ? failures + ' check(s) failed' : 'all browser checks passed');
    process.exitCode = failures ? 1 : 0;
}

/* Slider move -> shape solved and the SVG rebuilt (-> layout forced) ->
 * the next frame; the same for gamma, and for a design edit (Table I,
 * shape, advancement and Fig. 5 all redone).  Medians, after a warm-up. */
async function bench(page) {
    const r = await page.evaluate(async () => {
        const frame = () => new Promise((res) => requestAnimationFrame(() => res()));
        const med = (v) => { const w = [...v].sort((a, b) => a - b); return w[w.length >> 1]; };
        async function moves(id, n, value, ev) {
            const el = document.getElementById(id);
            const solve = [], sync = [], layout = [], painted = [];
            for (let i = 0; i < n + 5; i++) {
                await frame();
                const t0 = performance.now();
                el.value = value(i);
                el.dispatchEvent(new Event(ev));
                const t1 = performance.now();
                document.getElementById('shape-svg').getBoundingClientRect();
                document.body.offsetHeight;
                const t2 = performance.now();
                await frame();
                const t3 = performance.now();
                if (i >= 5) {
                    sync.push(t1 - t0);
                    layout.push(t2 - t0);
                    painted.push(t3 - t0);
                    const tm = window.somacTiming[id === 'gamma' ? 'advance' : 'shape'];
                    solve.push(tm.solve);
                }
            }
            return {solve: med(solve), sync: med(sync), layout: med(layout), painted: med(painted)};
        }
        const theta = await moves('theta', 60, (i) => String(-170 + (i * 37) % 340), 'input');
        const gamma = await moves('gamma', 40, (i) => String((i * 23) % 181), 'input');
        const edit = await moves('key-field.strength', 20, (i) => String(36 + (i % 8)), 'change');
        return {theta, gamma, edit, fig5: window.somacTiming.fig5.total};
    });
    const line = (what, x, solve) => console.log(what + ': ' + (solve ? 'solve ' + x.solve.toFixed(3) + ' ms, ' : '') +
        'solve + SVG rebuilt ' + x.sync.toFixed(3) + ' ms, + layout ' + x.layout.toFixed(3) +
        ' ms, next frame ' + x.painted.toFixed(1) + ' ms (medians)');
    line('theta slider -> forward shape (t = 6)', r.theta, true);
    line('gamma slider -> advancement (t = 2..6)', r.gamma, true);
    line('design edit -> Table I, shape, advancement, Fig. 5 (91 gamma)', r.edit, false);
    console.log('Fig. 5 alone, last edit: ' + r.fig5.toFixed(2) + ' ms');
}

main().catch((e) => {
    console.error('browser_test: ' + (e && e.stack || e));
    process.exitCode = 1;
});
