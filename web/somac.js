/* somac.js -- a small JavaScript API over libsomac compiled to WebAssembly
 * (somac_wasm.js, built by scripts/build_web.sh).  Every value is SI (m, T,
 * rad, N m, N m/rad); every call returns a plain object, and a failure is
 * {status: "error", code, message} with the library's own message.
 *
 *   const s = await Somac.load();
 *   s.set("field.strength", 35, "mT");      // or s.assign("field.strength=35mT")
 *   s.design();      // Table I: {kb, theta, alpha, target, steps, ...}
 *   s.shape(120 * Somac.DEG, 3);           // {alpha, torque, magnets, centerline, ...}
 *   s.advance(130 * Somac.DEG);            // {theta, pivot, sigma, dmax, ...}
 *   s.fig5(2 * Somac.DEG);                 // {gamma, cases: [{sigma, dmax}]}
 *   s.load("my.ini", text); s.ini();       // design files in and out
 *
 * Works in a browser (window.Somac) and in node (module.exports).
 */
(function (root) {
    'use strict';

    const DEG = Math.PI / 180;

    function wrap(M) {
        const str = (name, types, args) => JSON.parse(M.ccall(name, 'string', types, args));
        const api = {
            DEG,
            version: () => str('sw_version', [], []),
            /* every design key: {section, name, kind, unit, scale, lo, hi, value} */
            keys: () => str('sw_keys', [], []),
            /* "section.key=value" with the value's unit ("40 mT") */
            assign: (text) => str('sw_set', ['string'], [String(text)]),
            set: (key, value, unit) =>
                api.assign(key + '=' + (Array.isArray(value) ? value.join(',') : value) +
                           (unit ? ' ' + unit : '')),
            reset: () => str('sw_reset', [], []),
            load: (name, text) => str('sw_load', ['string', 'string'], [String(name), String(text)]),
            ini: () => M.ccall('sw_ini', 'string', [], []),
            derived: () => str('sw_derived', [], []),
            design: () => str('sw_design', [], []),
            stiffness: () => str('sw_stiffness', [], []),
            shape: (theta, t, perSpring = 12) =>
                str('sw_shape', ['number', 'number', 'number'], [theta, t, perSpring]),
            advance: (gamma, perSpring = 12) =>
                str('sw_advance', ['number', 'number'], [gamma, perSpring]),
            fig5: (step = 2 * DEG) => str('sw_fig5', ['number'], [step]),
            /* B (y, z) on a grid: source {kind: "uniform" | "coil pair" | "epm", ...} */
            field: (src, theta, box, ny, nz) => {
                const kind = {uniform: 0, 'coil pair': 1, epm: 2}[src.kind];
                if (kind === undefined)
                    return {status: 'error', code: 'invalid argument', message: 'unknown source kind'};
                const a = kind === 1 ? [src.radius, src.separation, 0, 0]
                        : kind === 2 ? [src.remanence, src.diameter, src.length, src.height]
                        : [0, 0, 0, 0];
                const c = src.centre || [0, 0];
                return str('sw_field', Array(14).fill('number'),
                           [kind, theta, ...a, c[0], c[1], box[0], box[1], box[2], box[3], ny, nz]);
            },
        };
        return api;
    }

    /* factory: the Emscripten module factory (createSomacModule) */
    async function load(factory) {
        const f = factory || root.createSomacModule;
        if (typeof f !== 'function')
            throw new Error('somac_wasm.js is not loaded (build it with scripts/build_web.sh)');
        return wrap(await f());
    }

    const Somac = {load, DEG};
    if (typeof module === 'object' && module.exports)
        module.exports = Somac;
    else
        root.Somac = Somac;
})(typeof window !== 'undefined' ? window : globalThis);
