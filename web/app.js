/* app.js -- the somac explorer page: design keys, Table I, forward shape,
 * advancement, Fig. 5; load/save INI; export SVG, PNG, JSON.  Plain DOM and
 * SVG; every number comes from libsomac (somac.js). */
(function () {
    'use strict';
    const DEG = Math.PI / 180;
    const NS = 'http://www.w3.org/2000/svg';
    const $ = (id) => document.getElementById(id);
    const fmt = (v, d) => (v === null || v === undefined ? '-' : v.toFixed(d));

    let S = null;              /* the library */
    const last = {};           /* last result per panel, for JSON export */
    const timing = {};         /* ms of the last solve + redraw per panel */
    let designName = '';

    function status(text, cls) {
        const el = $('status');
        el.textContent = text;
        el.className = 'status' + (cls ? ' ' + cls : '');
    }

    function showError(id, r) {
        const el = $(id);
        if (r && r.status === 'error') {
            el.hidden = false;
            el.textContent = r.code + ': ' + r.message;
            return true;
        }
        el.hidden = true;
        el.textContent = '';
        return false;
    }

    /* ---- design keys ---- */

    /* How a key is shown: its display unit and scale from the library's table;
     * stiffness in 1e-5 N m/rad as in Table I. */
    function display(k) {
        if (k.kind === 'list')
            return {unit: 'uN m/rad', scale: 1e6, send: 'uN m/rad'};
        if (k.kind === 'count')
            return {unit: '', scale: 1, send: ''};
        return {unit: k.unit, scale: k.scale, send: k.unit};
    }

    function keyText(k) {
        const d = display(k);
        if (k.kind === 'list')
            return k.value.map((v) => +(v * d.scale).toPrecision(12)).join(', ');
        if (k.kind === 'count')
            return String(k.value);
        return String(+(k.value * d.scale).toPrecision(12));
    }

    function buildKeys() {
        const body = $('keys').tBodies[0];
        body.textContent = '';
        for (const k of S.keys()) {
            const d = display(k);
            const tr = document.createElement('tr');
            const name = k.section + '.' + k.name;
            tr.innerHTML = '<td><code></code></td><td><input></td><td class="unit"></td>';
            tr.cells[0].firstChild.textContent = name;
            tr.cells[2].textContent = d.unit;
            const input = tr.cells[1].firstChild;
            input.id = 'key-' + name;
            input.dataset.key = name;
            input.value = keyText(k);
            input.title = k.kind === 'list' ? 'comma list, N values; empty: the recursive design'
                : k.kind === 'count' ? 'whole number 2..32'
                : 'valid (' + +(k.lo * d.scale).toPrecision(6) + ', ' +
                  +(k.hi * d.scale).toPrecision(6) + (k.hi_open ? ')' : ']') + ' ' + d.unit;
            /* live: every keystroke that makes a valid value is applied;
             * Enter or leaving the field applies it for good, or shows the
             * library's message and goes back to the value before the edit */
            input.addEventListener('focus', () => { input.dataset.before = keyText(keyOf(name)); });
            input.addEventListener('input', () => applyKey(k, input, true));
            input.addEventListener('change', () => applyKey(k, input, false));
            input.addEventListener('keydown', (e) => { if (e.key === 'Enter') applyKey(k, input, false); });
            body.appendChild(tr);
        }
        $('design-name').textContent = designName ? '(' + designName + ')' : '';
    }

    function keyOf(name) {
        return S.keys().find((k) => k.section + '.' + k.name === name);
    }

    function assignText(k, text) {
        const d = display(k);
        const name = k.section + '.' + k.name;
        if (k.kind === 'list' && text === '')
            return S.assign(name + '=');
        if (k.kind === 'list')
            /* each value without a unit gets the display unit */
            return S.assign(name + '=' + text.split(',').map((p) => p.trim()).map((p) =>
                /[a-df-zA-DF-Z]/.test(p) ? p : p + ' ' + d.send).join(','));
        return S.assign(name + '=' + (/[a-zA-Z]$/.test(text) || !d.send ? text : text + ' ' + d.send));
    }

    function applyKey(k, input, live) {
        const text = input.value.trim();
        const r = assignText(k, text);
        if (r.status === 'error') {
            input.classList.add('bad');
            if (!live) {
                showError('design-error', r);
                /* back to the design before this edit (a live keystroke may
                 * have applied part of it) */
                if (input.dataset.before !== undefined && assignText(k, input.dataset.before).status === 'ok')
                    refreshAll(input);
            }
            return;
        }
        input.classList.remove('bad');
        showError('design-error', null);
        if (!live)
            input.dataset.before = text;
        refreshAll(input);
    }

    function refreshKeys(editing) {
        for (const k of S.keys()) {
            const input = $('key-' + k.section + '.' + k.name);
            if (input && input !== editing) {
                input.value = keyText(k);
                input.classList.remove('bad');
            }
        }
        const dv = S.derived();
        $('derived').textContent = 'l_s = r_d α_d = ' + fmt(dv.spring_length * 1e3, 4) +
            ' mm, |m| = ' + dv.dipole_moment.toExponential(4) + ' A m², catheter length ' +
            fmt(dv.total_length * 1e3, 3) + ' mm';
        $('free').max = String(dv.segments);
        if (+$('free').value > dv.segments)
            $('free').value = String(dv.segments);
    }

    /* ---- Table I ---- */

    function drawTable1() {
        const r = S.design();
        last.design = r;
        const body = $('table1').tBodies[0];
        body.textContent = '';
        if (showError('table1-error', r)) {
            $('target').textContent = '';
            return;
        }
        for (let n = 1; n <= r.segments; n++) {
            const tr = body.insertRow();
            tr.insertCell().textContent = n;
            const kb = tr.insertCell();
            kb.textContent = fmt(r.kb[n - 1] * 1e5, 4);
            kb.dataset.si = String(r.kb[n - 1]);
            kb.className = 'kb';
            const th = tr.insertCell();
            const al = tr.insertCell();
            if (n >= 2) {
                th.textContent = fmt(r.theta[n - 2] / DEG, 4);
                th.dataset.si = String(r.theta[n - 2]);
                th.className = 'theta';
                al.textContent = r.alpha[n - 2].map((a) => fmt(a / DEG, 4)).join(' ');
                al.dataset.si = r.alpha[n - 2].map(String).join(' ');
                al.className = 'alpha';
            }
        }
        $('target').dataset.si = r.target.join(' ');
        $('target').textContent = 'lumen centre p_t = (' + fmt(r.target[0] * 1e3, 4) + ', ' +
            fmt(r.target[1] * 1e3, 4) + ') mm';
    }

    /* ---- drawing helpers ---- */

    function el(name, attrs, parent) {
        const e = document.createElementNS(NS, name);
        for (const a in attrs)
            e.setAttribute(a, attrs[a]);
        if (parent)
            parent.appendChild(e);
        return e;
    }

    /* A view of the y-z plane [m] in a 400 x 400 SVG: z up, y to the right. */
    function view(svg, half) {
        svg.textContent = '';
        const s = 190 / half;
        const X = (y) => 200 + y * s, Y = (z) => 200 - z * s;
        el('rect', {x: 0, y: 0, width: 400, height: 400, fill: '#fff'}, svg);
        const g = el('g', {stroke: '#eee', 'stroke-width': 1}, svg);
        const step = Math.pow(10, Math.floor(Math.log10(half))) / 2;
        for (let v = -Math.floor(half / step) * step; v <= half; v += step) {
            el('line', {x1: X(v), y1: 0, x2: X(v), y2: 400}, g);
            el('line', {x1: 0, y1: Y(v), x2: 400, y2: Y(v)}, g);
        }
        el('text', {x: 6, y: 394, 'font-size': 11, fill: '#888'}, svg).textContent =
            'grid ' + +(step * 1e3).toPrecision(3) + ' mm; y →, z ↑';
        return {X, Y, s};
    }

    function polyline(v, pts, attrs, parent) {
        return el('polyline', Object.assign({
            points: pts.map((p) => v.X(p[0]).toFixed(2) + ',' + v.Y(p[1]).toFixed(2)).join(' '),
            fill: 'none'}, attrs), parent);
    }

    /* The catheter: springs along the centreline, magnets as rectangles. */
    function drawCatheter(svg, v, r, colour, dv, opacity) {
        const g = el('g', {opacity: opacity === undefined ? 1 : opacity, class: 'catheter'}, svg);
        polyline(v, r.centerline, {stroke: colour, 'stroke-width': Math.max(1.5, dv.magnet_diameter * v.s * 0.35),
            'stroke-linecap': 'round', class: 'centerline'}, g);
        const t = r.magnets.length - 1;
        for (let i = 0; i <= t; i++) {
            const [y, z] = r.magnets[i];
            const phi = r.phi ? r.phi[i] : null;
            const w = dv.magnet_diameter * v.s, h = dv.magnet_length * v.s;
            const rot = phi === null ? 0 : phi / DEG;
            el('rect', {x: v.X(y) - w / 2, y: v.Y(z) - h / 2, width: w, height: h, rx: 1,
                fill: i === t ? '#555' : '#c0392b', stroke: '#222', 'stroke-width': 0.6,
                transform: 'rotate(' + (-rot).toFixed(3) + ' ' + v.X(y).toFixed(2) + ' ' + v.Y(z).toFixed(2) + ')'}, g);
        }
        return g;
    }

    function drawBase(svg, v) {
        el('rect', {x: v.X(-0.003), y: v.Y(-0.0012), width: 0.006 * v.s, height: 0.006 * v.s,
            fill: 'url(#hatch)', stroke: '#666'}, svg);
    }

    function hatch(svg) {
        const defs = el('defs', {}, svg);
        const p = el('pattern', {id: 'hatch', width: 6, height: 6, patternUnits: 'userSpaceOnUse',
            patternTransform: 'rotate(45)'}, defs);
        el('line', {x1: 0, y1: 0, x2: 0, y2: 6, stroke: '#999', 'stroke-width': 2}, p);
    }

    function arrow(svg, x, y, ang, len, colour, label) {
        const dx = -Math.sin(ang) * len, dy = -Math.cos(ang) * len;
        el('line', {x1: x, y1: y, x2: x + dx, y2: y + dy, stroke: colour, 'stroke-width': 2.5}, svg);
        const hx = x + dx, hy = y + dy, a = Math.atan2(dy, dx);
        el('polygon', {points: [hx, hy, hx - 9 * Math.cos(a - 0.4), hy - 9 * Math.sin(a - 0.4),
            hx - 9 * Math.cos(a + 0.4), hy - 9 * Math.sin(a + 0.4)].map((q) => q.toFixed(1)).join(' '),
            fill: colour}, svg);
        if (label)
            el('text', {x: hx + 6, y: hy + 4, 'font-size': 13, fill: colour}, svg).textContent = label;
    }

    /* The field of a source over the view, as arrows (drawing only: the
     * model's solve uses the uniform field |B| u(theta)). */
    function drawSource(svg, v, theta, half) {
        const kind = $('source').value;
        $('source-info').textContent = '';
        if (kind === 'none')
            return;
        const src = kind === 'coil pair' ? {kind, radius: 0.05, separation: 0.05}
            : kind === 'epm' ? {kind, remanence: 1.42, diameter: 0.02, length: 0.02, height: 0}
            : {kind};
        const n = 15;
        const r = S.field(src, theta, [-half, half, -half, half], n, n);
        last.field = r;
        if (r.status === 'error') {
            $('source-info').textContent = 'source: ' + r.message;
            return;
        }
        const g = el('g', {class: 'field', opacity: 0.55}, svg);
        let bmax = 0;
        for (const b of r.B)
            if (b) bmax = Math.max(bmax, Math.hypot(b[0], b[1]));
        const cell = 2 * half / (n - 1) * v.s * 0.42;
        r.B.forEach((b, k) => {
            if (!b) return;
            const i = k % n, j = Math.floor(k / n);
            const y = -half + 2 * half * i / (n - 1), z = -half + 2 * half * j / (n - 1);
            const m = Math.hypot(b[0], b[1]);
            if (!(m > 0)) return;
            const x0 = v.X(y), y0 = v.Y(z), dx = b[0] / m * cell, dy = -b[1] / m * cell;
            const c = 'hsl(' + (220 - 200 * m / bmax).toFixed(0) + ',70%,45%)';
            el('line', {x1: x0 - dx, y1: y0 - dy, x2: x0 + dx, y2: y0 + dy, stroke: c, 'stroke-width': 1.2}, g);
            el('circle', {cx: x0 + dx, cy: y0 + dy, r: 1.6, fill: c}, g);
        });
        $('source-info').textContent = 'source: ' + r.source + ', |B| up to ' + (bmax * 1e3).toFixed(1) +
            ' mT in view (arrows: direction; colour: magnitude). Drawing only: the shape is solved in the uniform field |B| u(θ).';
    }

    /* ---- forward shape ---- */

    function drawShape() {
        const t0 = performance.now();
        const theta = +$('theta').value * DEG, t = +$('free').value;
        $('theta-out').textContent = (+$('theta').value).toFixed(1);
        $('free-out').textContent = t;
        const r = S.shape(theta, t, 12);
        const t1 = performance.now();
        last.shape = r;
        const svg = $('shape-svg');
        const dv = S.derived();
        const v = view(svg, dv.total_length * 1.05);
        hatch(svg);
        drawBase(svg, v);
        drawSource(svg, v, theta, dv.total_length * 1.05);
        arrow(svg, 350, 60, theta, 40, '#2471a3', 'B');
        const body = $('shape-table').tBodies[0];
        body.textContent = '';
        svg.dataset.state = 'error';
        if (showError('shape-error', r)) {
            el('text', {x: 200, y: 200, 'text-anchor': 'middle', 'font-size': 14, fill: '#b03a2e',
                class: 'failure'}, svg).textContent = 'no shape: ' + r.code;
            $('shape-info').textContent = '';
        } else {
            drawCatheter(svg, v, r, '#7f8c8d', dv);
            /* the spring angles beside their springs */
            const lab = el('g', {'font-size': 10, fill: '#1a5276', class: 'alpha-labels'}, svg);
            for (let n = 1; n <= t; n++) {
                const a = r.magnets[n - 1], b = r.magnets[n];
                const mx = v.X((a[0] + b[0]) / 2), my = v.Y((a[1] + b[1]) / 2);
                const dx = v.X(a[0]) - v.X(b[0]), dy = v.Y(a[1]) - v.Y(b[1]), L = Math.hypot(dx, dy) || 1;
                el('text', {x: (mx - dy / L * 13).toFixed(1), y: (my + dx / L * 13 + 3).toFixed(1),
                    'text-anchor': 'middle'}, lab).textContent = (r.alpha[n - 1] / DEG).toFixed(1) + '°';
            }
            svg.dataset.state = 'ok';
            for (let n = 1; n <= t; n++) {
                const tr = body.insertRow();
                tr.insertCell().textContent = n;
                tr.insertCell().textContent = fmt(r.alpha[n - 1] / DEG, 4);
                tr.insertCell().textContent = fmt(r.torque[n - 1] * 1e6, 4);
            }
            const tip = r.magnets[0];
            $('shape-info').textContent = 'tip (' + fmt(tip[0] * 1e3, 3) + ', ' + fmt(tip[1] * 1e3, 3) +
                ') mm; ' + r.solver.method + ', ' + r.solver.iterations + ' iterations, residual ' +
                r.solver.residual.toExponential(1) + ' rad' + (r.snaps ? '; snaps: ' + r.snaps : '') +
                (r.contact ? '; warning: magnets ' + r.contact[0] + ' and ' + r.contact[1] +
                 ' overlap (the model has no contact)' : '');
        }
        timing.shape = {solve: t1 - t0, total: performance.now() - t0};
        showTiming();
    }

    /* ---- advancement ---- */

    function drawAdvance() {
        const t0 = performance.now();
        const gamma = +$('gamma').value * DEG;
        $('gamma-out').textContent = (+$('gamma').value).toFixed(0);
        const r = S.advance(gamma, 12);
        const t1 = performance.now();
        last.advance = r;
        const svg = $('advance-svg');
        const dv = S.derived();
        const v = view(svg, dv.total_length * 1.05);
        hatch(svg);
        drawBase(svg, v);
        const body = $('advance-table').tBodies[0];
        body.textContent = '';
        svg.dataset.state = 'error';
        if (showError('advance-error', r)) {
            el('text', {x: 200, y: 200, 'text-anchor': 'middle', 'font-size': 14, fill: '#b03a2e',
                class: 'failure'}, svg).textContent = 'no advancement: ' + r.code;
            $('advance-info').textContent = '';
        } else {
            const n = r.theta.length;
            for (let i = 0; i < n; i++) {
                const hue = 210 - 180 * i / Math.max(1, n - 1);
                drawCatheter(svg, v, {centerline: r.centerline[i], magnets: r.magnets[i],
                    phi: r.phi[i]}, 'hsl(' + hue + ',55%,45%)', dv, 0.55 + 0.45 * i / Math.max(1, n - 1));
            }
            /* the lumen direction: from the mean pivot toward the lumen centre */
            const pm = r.pivot.reduce((a, p) => [a[0] + p[0] / n, a[1] + p[1] / n], [0, 0]);
            const d = [r.target[0] - pm[0], r.target[1] - pm[1]];
            const L = Math.hypot(d[0], d[1]), reach = dv.total_length;
            el('line', {x1: v.X(pm[0]), y1: v.Y(pm[1]), x2: v.X(pm[0] + d[0] / L * reach),
                y2: v.Y(pm[1] + d[1] / L * reach), stroke: '#27ae60', 'stroke-dasharray': '6 4',
                'stroke-width': 1.5}, svg);
            for (const p of r.pivot)
                el('rect', {x: v.X(p[0]) - 4, y: v.Y(p[1]) - 4, width: 8, height: 8, fill: 'none',
                    stroke: '#000', 'stroke-width': 1.5, class: 'pivot'}, svg);
            for (let i = 0; i < n; i++) {
                const tr = body.insertRow();
                tr.insertCell().textContent = i + 2;
                tr.insertCell().textContent = fmt(r.theta[i] / DEG, 4);
                tr.insertCell().textContent = fmt(r.pivot[i][0] * 1e3, 4);
                tr.insertCell().textContent = fmt(r.pivot[i][1] * 1e3, 4);
            }
            $('advance-info').textContent = 'σ_γ = ' + fmt(r.sigma * 1e3, 4) + ' mm, d_γ,max = ' +
                fmt(r.dmax * 1e3, 4) + ' mm (squares: the pivot, magnet t in state t; dashed: toward the lumen centre)';
            svg.dataset.state = 'ok';
        }
        timing.advance = {solve: t1 - t0, total: performance.now() - t0};
        showTiming();
        markFig5();
    }

    /* ---- Fig. 5 ---- */

    let fig5Geom = null;
    function drawFig5() {
        const t0 = performance.now();
        const r = S.fig5(2 * DEG);
        last.fig5 = r;
        const svg = $('fig5-svg');
        svg.textContent = '';
        el('rect', {x: 0, y: 0, width: 600, height: 300, fill: '#fff'}, svg);
        if (r.status === 'error') {
            el('text', {x: 300, y: 150, 'text-anchor': 'middle', fill: '#b03a2e'}, svg).textContent =
                r.code + ': ' + r.message;
            $('fig5-info').textContent = '';
            fig5Geom = null;
            return;
        }
        const sig = r.cases.map((c) => c.sigma === null ? null : c.sigma * 1e3);
        const dm = r.cases.map((c) => c.dmax === null ? null : c.dmax * 1e3);
        const ymax = Math.max(1e-6, ...dm.filter((x) => x !== null), ...sig.filter((x) => x !== null)) * 1.15;
        const X = (g) => 60 + g / Math.PI * 510, Y = (y) => 260 - y / ymax * 230;
        fig5Geom = {X, Y};
        const axes = el('g', {stroke: '#000', 'font-size': 11}, svg);
        el('line', {x1: 60, y1: 260, x2: 570, y2: 260}, axes);
        el('line', {x1: 60, y1: 260, x2: 60, y2: 25}, axes);
        for (let g = 0; g <= 180; g += 30) {
            el('line', {x1: X(g * DEG), y1: 260, x2: X(g * DEG), y2: 265}, axes);
            el('text', {x: X(g * DEG), y: 278, 'text-anchor': 'middle', stroke: 'none'}, axes).textContent = g;
        }
        const step = Math.pow(10, Math.floor(Math.log10(ymax))) * (ymax / Math.pow(10, Math.floor(Math.log10(ymax))) > 4 ? 1 : 0.5);
        for (let y = 0; y <= ymax; y += step) {
            el('line', {x1: 55, y1: Y(y), x2: 60, y2: Y(y)}, axes);
            el('text', {x: 52, y: Y(y) + 4, 'text-anchor': 'end', stroke: 'none'}, axes).textContent = +y.toPrecision(3);
        }
        el('text', {x: 315, y: 295, 'text-anchor': 'middle', 'font-size': 12}, svg).textContent = 'γ [deg]';
        el('text', {x: 14, y: 140, 'font-size': 12, transform: 'rotate(-90 14 140)', 'text-anchor': 'middle'}, svg).textContent = 'error [mm]';
        const line = (vals, colour, label, ly) => {
            let d = '', pen = false;
            vals.forEach((y, i) => {
                if (y === null) { pen = false; return; }
                d += (pen ? 'L' : 'M') + X(r.gamma[i]).toFixed(1) + ' ' + Y(y).toFixed(1);
                pen = true;
            });
            el('path', {d, fill: 'none', stroke: colour, 'stroke-width': 2}, svg);
            el('line', {x1: 80, y1: ly, x2: 105, y2: ly, stroke: colour, 'stroke-width': 2}, svg);
            el('text', {x: 110, y: ly + 4, 'font-size': 12}, svg).textContent = label;
        };
        line(sig, '#2471a3', 'σ_γ (eq. 14)', 36);
        line(dm, '#c0392b', 'd_γ,max (eq. 15)', 54);
        el('line', {id: 'fig5-mark', x1: 0, y1: 25, x2: 0, y2: 260, stroke: '#888', 'stroke-dasharray': '3 3'}, svg);
        const bad = r.cases.filter((c) => c.status !== 'ok');
        const ok = sig.filter((x) => x !== null);
        $('fig5-info').textContent = 'γ = 0..180° in 2° steps: max σ_γ = ' + fmt(Math.max(...ok), 4) +
            ' mm, max d_γ,max = ' + fmt(Math.max(...dm.filter((x) => x !== null)), 4) + ' mm' +
            (bad.length ? '; ' + bad.length + ' directions failed: ' + bad[0].message : '') +
            ' (' + (performance.now() - t0).toFixed(1) + ' ms)';
        timing.fig5 = {total: performance.now() - t0};
        markFig5();
    }

    function markFig5() {
        const m = document.getElementById('fig5-mark');
        if (m && fig5Geom) {
            const x = fig5Geom.X(+$('gamma').value * DEG);
            m.setAttribute('x1', x);
            m.setAttribute('x2', x);
        }
    }

    function showTiming() {
        const p = [];
        if (timing.shape)
            p.push('shape solve ' + timing.shape.solve.toFixed(2) + ' ms, with redraw ' + timing.shape.total.toFixed(2) + ' ms');
        if (timing.advance)
            p.push('advancement ' + timing.advance.solve.toFixed(2) + ' ms, with redraw ' + timing.advance.total.toFixed(2) + ' ms');
        if (timing.fig5)
            p.push('Fig. 5 ' + timing.fig5.total.toFixed(1) + ' ms');
        $('timing').textContent = p.join('; ') + '.';
        window.somacTiming = timing;
    }

    function refreshAll(editing) {
        refreshKeys(editing);
        drawTable1();
        drawShape();
        drawAdvance();
        drawFig5();
    }

    /* ---- files and exports ---- */

    function download(name, type, data) {
        const a = document.createElement('a');
        a.href = URL.createObjectURL(new Blob([data], {type}));
        a.download = name;
        document.body.appendChild(a);
        a.click();
        setTimeout(() => { URL.revokeObjectURL(a.href); a.remove(); }, 1000);
    }

    function svgText(id) {
        const svg = $(id).cloneNode(true);
        svg.setAttribute('xmlns', NS);
        const vb = svg.getAttribute('viewBox').split(' ');
        svg.setAttribute('width', vb[2]);
        svg.setAttribute('height', vb[3]);
        return '<?xml version="1.0" encoding="UTF-8"?>\n' + new XMLSerializer().serializeToString(svg);
    }

    function exportPng(id) {
        const text = svgText(id);
        const vb = $(id).getAttribute('viewBox').split(' ').map(Number);
        const img = new Image();
        img.onload = () => {
            const c = document.createElement('canvas');
            c.width = vb[2] * 2;
            c.height = vb[3] * 2;
            const ctx = c.getContext('2d');
            ctx.drawImage(img, 0, 0, c.width, c.height);
            c.toBlob((b) => download(id.replace('-svg', '') + '.png', 'image/png', b));
        };
        img.src = 'data:image/svg+xml;charset=utf-8,' + encodeURIComponent(text);
    }

    function loadText(name, text) {
        const r = S.load(name, text);
        if (r.status === 'error') {
            status('design file not loaded: ' + r.message, 'bad');
            showError('design-error', r);
            return r;
        }
        designName = name;
        buildKeys();
        showError('design-error', null);
        refreshAll();
        status('loaded ' + name, 'good');
        return r;
    }

    function wire() {
        $('theta').addEventListener('input', drawShape);
        $('free').addEventListener('input', drawShape);
        $('source').addEventListener('change', drawShape);
        $('gamma').addEventListener('input', drawAdvance);
        $('reset').addEventListener('click', () => {
            S.reset();
            designName = '';
            buildKeys();
            showError('design-error', null);
            refreshAll();
            status("the paper's SO-MAC design", 'good');
        });
        $('save-ini').addEventListener('click', () => download(designName || 'design.ini', 'text/plain', S.ini()));
        $('load-ini').addEventListener('change', (e) => {
            const f = e.target.files[0];
            if (!f)
                return;
            f.text().then((text) => loadText(f.name, text));
            e.target.value = '';
        });
        for (const b of document.querySelectorAll('[data-svg]'))
            b.addEventListener('click', () => download(b.dataset.svg.replace('-svg', '') + '.svg',
                'image/svg+xml', svgText(b.dataset.svg)));
        for (const b of document.querySelectorAll('[data-png]'))
            b.addEventListener('click', () => exportPng(b.dataset.png));
        for (const b of document.querySelectorAll('[data-json]'))
            b.addEventListener('click', () => download(b.dataset.json + '.json', 'application/json',
                JSON.stringify(last[b.dataset.json], null, 1)));
    }

    /* For tests and the console. */
    window.somacExplorer = {
        get lib() { return S; },
        loadText, svgText, last,
        ini: () => S.ini(),
    };

    Somac.load().then((lib) => {
        S = lib;
        $('version').textContent = S.version();
        wire();
        const pre = window.SOMAC_PRELOAD;
        let r = null;
        if (pre && pre.ini)
            r = loadText(pre.name || 'design.ini', pre.ini);
        /* --set overrides given to `somac explore`, applied after the file */
        for (const a of (pre && pre.sets) || []) {
            const q = S.assign(a);
            if (q.status === 'error') {
                status('--set ' + a + ': ' + q.message, 'bad');
                r = q;
                break;
            }
            r = r && r.status === 'error' ? r : {status: 'ok'};
        }
        if (pre && pre.sets && pre.sets.length && r.status === 'ok') {
            buildKeys();
            refreshAll();
            status('loaded ' + (designName || "the paper's design") + ' with --set ' + pre.sets.join(' '), 'good');
        }
        if (!r || r.status === 'error') {
            buildKeys();
            refreshAll();
        }
        if (!r)
            status('ready: the paper\'s SO-MAC design', 'good');
        document.body.dataset.ready = '1';
    }).catch((e) => {
        status('the library did not load: ' + e.message, 'bad');
        document.body.dataset.ready = 'failed';
    });
})();
