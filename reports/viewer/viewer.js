// hybridmap's 3D view of one session (reports/viewer.h, docs/report.md "3D view"). The page
// carries everything: #hm-meta (JSON: origin, layers, CRS fit, stations, trajectory, notes),
// #hm-map and #hm-coarse (Draco, base64), #hm-draco-wasm (Draco's decoder), HMThree (three.js)
// and DracoDecoderModule. Positions are drawn relative to meta.origin (map frame); picks read
// map coordinates and, when georeferenced, CRS coordinates through the fitted polynomial.
// window.hmViewer is the page's scripting interface (tests drive it).
(function () {
  'use strict';
  const T = HMThree;
  const meta = JSON.parse(document.getElementById('hm-meta').textContent);
  const api = { ready: false, error: null, meta, lastPick: null };
  window.hmViewer = api;

  const el = (tag, attrs, text) => {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
    if (text !== undefined) e.textContent = text;
    return e;
  };
  const fmt = (v, d = 3) => Number(v).toFixed(d);
  const panel = el('div', { id: 'hm-panel' });
  document.body.appendChild(panel);
  const status = el('div', { id: 'hm-status' }, 'Decoding the maps…');
  panel.append(el('h1', {}, '3D view: ' + meta.session), status);

  function fail(e) {
    api.error = String((e && e.message) || e);
    status.textContent = 'The view could not be drawn: ' + api.error;
    status.className = 'fail';
    console.error('hybridmap viewer: ' + api.error);
  }

  function bytesOf(id) {
    const s = document.getElementById(id).textContent.trim();
    if (!s) return null;
    const bin = atob(s), out = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; ++i) out[i] = bin.charCodeAt(i);
    return out;
  }

  // Draco → typed arrays: position (float32 ×3, relative to meta.origin), rgb (uint8 ×3) and
  // the named generic attributes written by reports/viewer_page.cpp.
  function decode(draco, bytes) {
    const dec = new draco.Decoder(), pc = new draco.PointCloud();
    const st = dec.DecodeArrayToPointCloud(bytes, bytes.length, pc);
    if (!st.ok()) throw new Error('Draco: ' + st.error_msg());
    const n = pc.num_points();
    const read = (id, type, comps, Arr, heap) => {
      const nbytes = n * comps * Arr.BYTES_PER_ELEMENT, ptr = draco._malloc(nbytes);
      dec.GetAttributeDataArrayForAllPoints(pc, dec.GetAttribute(pc, id), type, nbytes, ptr);
      const out = new Arr(draco[heap].buffer, ptr, n * comps).slice();
      draco._free(ptr);
      return out;
    };
    const out = { n };
    out.position = read(dec.GetAttributeId(pc, draco.POSITION), draco.DT_FLOAT32, 3,
                        Float32Array, 'HEAPF32');
    const cid = dec.GetAttributeId(pc, draco.COLOR);
    if (cid >= 0) out.rgb = read(cid, draco.DT_UINT8, 3, Uint8Array, 'HEAPU8');
    for (const [name, type, Arr, heap] of [
      ['intensity', draco.DT_UINT8, Uint8Array, 'HEAPU8'],
      ['tls_distance_dmm', draco.DT_UINT16, Uint16Array, 'HEAPU16'],
      ['colored', draco.DT_UINT8, Uint8Array, 'HEAPU8']]) {
      const id = dec.GetAttributeIdByMetadataEntry(pc, 'name', name);
      if (id >= 0) out[name] = read(id, type, 1, Arr, heap);
    }
    if (out.tls_distance_dmm) {  // 0.1 mm steps, 65535 = outside the overlap → −1
      out.tls_distance_mm = Float32Array.from(out.tls_distance_dmm, (v) => (v === 65535 ? -1 : v / 10));
      delete out.tls_distance_dmm;
    }
    draco.destroy(pc), draco.destroy(dec);
    return out;
  }

  // Five-stop ramp (blue, cyan, green, yellow, red) for t in [0, 1].
  const RAMP = [[0.1, 0.2, 0.9], [0, 0.8, 0.9], [0.1, 0.8, 0.1], [0.95, 0.9, 0.1], [0.9, 0.1, 0.1]];
  function ramp(t, out, o) {
    const x = Math.min(Math.max(t, 0), 1) * (RAMP.length - 1);
    const i = Math.min(Math.floor(x), RAMP.length - 2), f = x - i;
    for (let c = 0; c < 3; ++c) out[o + c] = RAMP[i][c] * (1 - f) + RAMP[i + 1][c] * f;
  }
  function quantiles(values, qs, valid) {
    const s = [];
    const step = Math.max(1, Math.floor(values.length / 100000));
    for (let i = 0; i < values.length; i += step) if (valid(values[i])) s.push(values[i]);
    s.sort((a, b) => a - b);
    return qs.map((q) => (s.length ? s[Math.min(s.length - 1, Math.floor(q * s.length))] : 0));
  }

  const MODES = { rgb: 'RGB (colourized)', intensity: 'intensity', height: 'height',
                  tls_distance: 'distance to TLS' };
  // Fills `col` (float ×3) for one layer; returns the legend text.
  function colourize(d, mode, col) {
    const n = d.n;
    if (mode === 'rgb' && d.rgb) {
      for (let i = 0; i < 3 * n; ++i) col[i] = d.rgb[i] / 255;
      const shown = d.colored ? d.colored.reduce((a, b) => a + b, 0) : n;
      return 'colours from the ring camera; grey: not seen by any image (' +
             fmt(100 * shown / n, 1) + ' % coloured)';
    }
    let values, lo, hi, unit = '', valid = (v) => Number.isFinite(v);
    if (mode === 'height') {
      values = new Float32Array(n);
      for (let i = 0; i < n; ++i) values[i] = d.position[3 * i + 2] + meta.origin[2];
      [lo, hi] = quantiles(values, [0.02, 0.98], valid);
      unit = ' m (map z)';
    } else if (mode === 'tls_distance' && d.tls_distance_mm) {
      values = d.tls_distance_mm;
      valid = (v) => v >= 0;
      lo = 0;
      hi = Math.max(1, quantiles(values, [0.95], valid)[0]);
      unit = ' mm |point-to-plane| to the registered TLS; dark grey: outside the overlap';
    } else if (d.intensity) {
      values = d.intensity;
      [lo, hi] = quantiles(values, [0.02, 0.98], valid);
      for (let i = 0; i < n; ++i) {
        const g = 0.15 + 0.85 * Math.min(Math.max((values[i] - lo) / (hi - lo || 1), 0), 1);
        col[3 * i] = col[3 * i + 1] = col[3 * i + 2] = g;
      }
      return 'intensity ' + fmt(lo, 0) + ' (dark) … ' + fmt(hi, 0) + ' (light)';
    } else {
      col.fill(0.6);
      return MODES[mode] + ': not in this map';
    }
    for (let i = 0; i < n; ++i) {
      if (valid(values[i])) ramp((values[i] - lo) / (hi - lo || 1), col, 3 * i);
      else col[3 * i] = col[3 * i + 1] = col[3 * i + 2] = 0.25;
    }
    return fmt(lo, mode === 'height' ? 2 : 1) + ' (blue) … ' + fmt(hi, mode === 'height' ? 2 : 1) +
           ' (red)' + unit;
  }

  function toCrs(p) {  // map point (absolute) → CRS, reports/viewer.h CrsFit
    const c = meta.crs;
    const d = [0, 1, 2].map((a) => (p[a] - c.centre[a]) / c.scale_m);
    const m = [1, d[0], d[1], d[2], d[0] * d[0], d[0] * d[1], d[0] * d[2], d[1] * d[1],
               d[1] * d[2], d[2] * d[2]];
    return [0, 1, 2].map((r) => c.offset[r] + m.reduce((s, v, k) => s + v * c.coeffs[10 * r + k], 0));
  }

  function main(draco) {
    const map = decode(draco, bytesOf('hm-map'));
    const coarseBytes = bytesOf('hm-coarse');
    const renderer = new T.WebGLRenderer({ antialias: false, preserveDrawingBuffer: true });
    renderer.outputColorSpace = 'srgb-linear';  // vertex colours are the map's 8-bit values
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    // In the output's space too: the screen's background is #101418 exactly.
    renderer.setClearColor(new T.Color().setRGB(0x10 / 255, 0x14 / 255, 0x18 / 255, 'srgb-linear'));
    document.body.appendChild(renderer.domElement);
    renderer.domElement.id = 'hm-canvas';
    const scene = new T.Scene();
    const camera = new T.PerspectiveCamera(50, 1, 0.05, 5000);
    camera.up.set(0, 0, 1);  // map z is up; OrbitControls orbits about camera.up
    const controls = new T.OrbitControls(camera, renderer.domElement);
    controls.screenSpacePanning = true;
    // Points above `clip` (map z) are hidden, so that a building is seen from inside: by
    // default the ceiling goes (15 % of the height range below its top).
    renderer.localClippingEnabled = true;
    const zq = quantiles(Float32Array.from({ length: map.n }, (_, i) => map.position[3 * i + 2]),
                         [0.01, 0.99], Number.isFinite);
    const clipPlane = new T.Plane(new T.Vector3(0, 0, -1), zq[1] - 0.15 * (zq[1] - zq[0]));
    const layers = {};
    function addLayer(name, d) {
      const g = new T.BufferGeometry();
      g.setAttribute('position', new T.BufferAttribute(d.position, 3));
      g.setAttribute('color', new T.BufferAttribute(new Float32Array(3 * d.n), 3));
      g.computeBoundingSphere();
      const mat = new T.PointsMaterial({ size: 2, sizeAttenuation: false, vertexColors: true,
                                         clippingPlanes: [clipPlane] });
      const pts = new T.Points(g, mat);
      scene.add(pts);
      layers[name] = { d, pts, g, mat };
    }
    addLayer('map', map);
    const rel = (p) => [p[0] - meta.origin[0], p[1] - meta.origin[1], p[2] - meta.origin[2]];
    const stations = new T.Group();
    for (const s of meta.stations) {
      const m = new T.Mesh(new T.SphereGeometry(0.12, 16, 8),
                           new T.MeshBasicMaterial({ color: 0xff00ff }));
      m.position.set(...rel(s.xyz));
      stations.add(m);
    }
    scene.add(stations);
    let traj = null;
    if (meta.trajectory.length > 1) {
      const tg = new T.BufferGeometry();
      tg.setAttribute('position', new T.Float32BufferAttribute(meta.trajectory.flatMap(rel), 3));
      traj = new T.Line(tg, new T.LineBasicMaterial({ color: 0xffa500 }));
      scene.add(traj);
    }
    const picks = [];
    const pickGeom = new T.BufferGeometry();
    const pickPts = new T.Points(pickGeom, new T.PointsMaterial(
      { size: 10, sizeAttenuation: false, color: 0xff00ff, depthTest: false }));
    const pickLine = new T.Line(pickGeom, new T.LineBasicMaterial({ color: 0xff00ff,
                                                                    depthTest: false }));
    pickPts.renderOrder = pickLine.renderOrder = 1;
    scene.add(pickPts, pickLine);

    // The panel: colour modes (those the map lacks are disabled and say why), layers, picks.
    const sel = el('select', { id: 'hm-colour' });
    const attrs = meta.map.attributes;
    for (const [k, label] of Object.entries(MODES)) {
      const ok = attrs.includes(k);
      const o = el('option', { value: k }, label + (ok ? '' : ' (not available)'));
      if (!ok) o.disabled = true;
      sel.appendChild(o);
    }
    sel.value = attrs[0];
    const legend = el('div', { id: 'hm-legend' });
    const row = (id, text, checked) => {
      const l = el('label', {}), c = el('input', { type: 'checkbox', id });
      c.checked = checked, l.append(c, ' ' + text);
      return [l, c];
    };
    const [coarseRow, coarseBox] = row('hm-show-coarse', meta.coarse
      ? 'coarse map (' + meta.coarse.points.toLocaleString('en') + ' points)'
      : 'coarse map (not in this session)', false);
    coarseBox.disabled = !meta.coarse;
    const [stRow, stBox] = row('hm-show-stations', 'stations (' + meta.stations.length + ')', true);
    const [trRow, trBox] = row('hm-show-trajectory', 'trajectory', true);
    const size = el('input', { type: 'range', id: 'hm-size', min: 1, max: 8, value: 2 });
    const sizeRow = el('label', {}, 'point size '); sizeRow.append(size);
    const clipTop = zq[1] + 0.05 * (zq[1] - zq[0]) + 0.01;
    const clip = el('input', { type: 'range', id: 'hm-clip', min: zq[0], max: clipTop,
                               step: 0.01, value: clipPlane.constant });
    const clipText = el('span', {});
    const clipRow = el('label', {}, 'hide above '); clipRow.append(clip, clipText);
    const showClip = () => { clipText.textContent = ' z ' + fmt(clipPlane.constant + meta.origin[2], 2) + ' m'; };
    showClip();
    clip.addEventListener('input', () => { clipPlane.constant = Number(clip.value); showClip(); redraw(); });
    const reset = el('button', { id: 'hm-reset' }, 'reset view'),
      clear = el('button', { id: 'hm-clear' }, 'clear picks');
    const pickBox = el('div', { id: 'hm-pick' },
                       'Click a point for its coordinates; a second click gives the distance.');
    const frame = el('div', { id: 'hm-frame' }, meta.crs
      ? 'CRS ' + meta.crs.code + ' (height: ' + meta.crs.height + '); map → CRS fit within ' +
        fmt(1000 * meta.crs.fit_max_error_m, 3) + ' mm'
      : 'local map frame (the session has no georeference)');
    const notes = el('ul', { id: 'hm-notes' });
    for (const n of meta.notes) notes.append(el('li', {}, n));
    const m = meta.map;
    const facts = el('div', {}, m.points.toLocaleString('en') + ' of ' +
      m.source_points.toLocaleString('en') + ' points of the ' + m.source + ' map, one per ' +
      fmt(100 * m.voxel_m, 1) + ' cm voxel; Draco bound ' + fmt(1000 * m.position_error_bound_m, 2) +
      ' mm');
    const colourRow = el('label', {}, 'colour '); colourRow.append(sel);
    panel.append(facts, frame, colourRow, legend, coarseRow, stRow, trRow, sizeRow, clipRow, reset,
                 clear,
                 pickBox, notes);

    let frameId = 0;
    const render = () => { frameId = 0; renderer.render(scene, camera); };
    const redraw = () => { if (!frameId) frameId = requestAnimationFrame(render); };
    controls.addEventListener('change', redraw);
    function setColour(mode) {
      for (const L of Object.values(layers)) {
        const txt = colourize(L.d, mode, L.g.attributes.color.array);
        L.g.attributes.color.needsUpdate = true;
        if (L === layers.map) legend.textContent = txt;
      }
      redraw();
    }
    sel.addEventListener('change', () => setColour(sel.value));
    coarseBox.addEventListener('change', () => {
      if (coarseBox.checked && !layers.coarse) {
        addLayer('coarse', decode(draco, coarseBytes));
        layers.coarse.mat.size = Number(size.value);
        setColour(sel.value);
      }
      if (layers.coarse) layers.coarse.pts.visible = coarseBox.checked;
      redraw();
    });
    stBox.addEventListener('change', () => { stations.visible = stBox.checked; redraw(); });
    trBox.addEventListener('change', () => { if (traj) traj.visible = trBox.checked; redraw(); });
    size.addEventListener('input', () => {
      for (const L of Object.values(layers)) L.mat.size = Number(size.value);
      redraw();
    });

    function resize() {
      renderer.setSize(window.innerWidth, window.innerHeight);
      camera.aspect = window.innerWidth / window.innerHeight;
      camera.updateProjectionMatrix();
      redraw();
    }
    window.addEventListener('resize', resize);
    const sphere = layers.map.g.boundingSphere;
    function resetView() {
      controls.target.copy(sphere.center);
      const r = Math.max(sphere.radius, 1);
      camera.position.set(sphere.center.x - 0.6 * r, sphere.center.y - 1.2 * r,
                          sphere.center.z + 1.4 * r);
      camera.near = r / 1000;
      camera.far = r * 20;
      camera.updateProjectionMatrix();
      controls.update();
      redraw();
    }
    reset.addEventListener('click', resetView);

    // Picking: the map (and coarse map when shown) within a few pixels of the ray; of the
    // points in the nearest depth band, the one closest to the ray.
    const ray = new T.Raycaster();
    function pickAt(x, y) {
      const r = renderer.domElement.getBoundingClientRect();
      const ndc = new T.Vector2(((x - r.left) / r.width) * 2 - 1, -((y - r.top) / r.height) * 2 + 1);
      ray.setFromCamera(ndc, camera);
      const dist = camera.position.distanceTo(controls.target);
      const px = 2 * dist * Math.tan((camera.fov * Math.PI) / 360) / r.height;
      ray.params.Points.threshold = 4 * px;
      const objs = Object.values(layers).filter((L) => L.pts.visible).map((L) => L.pts);
      const hits = ray.intersectObjects(objs, false);
      api.lastPick = null;
      if (!hits.length) return null;
      const shown = hits.filter((h) =>  // the clipped ones are not on screen
        h.object.geometry.attributes.position.getZ(h.index) <= clipPlane.constant);
      if (!shown.length) return null;
      const band = shown[0].distance + 3 * ray.params.Points.threshold;
      let best = shown[0];
      for (const h of shown) if (h.distance <= band && h.distanceToRay < best.distanceToRay) best = h;
      const pos = best.object.geometry.attributes.position;
      const local = [pos.getX(best.index), pos.getY(best.index), pos.getZ(best.index)];
      const p = local.map((v, a) => v + meta.origin[a]);
      const out = { map: p, crs: meta.crs ? toCrs(p) : null, local,
                    layer: best.object === layers.map.pts ? 'map' : 'coarse', index: best.index };
      picks.push((api.lastPick = out));
      if (picks.length > 2) picks.shift();
      showPicks();
      return out;
    }
    function showPicks() {
      pickGeom.setAttribute('position', new T.Float32BufferAttribute(picks.flatMap((q) => q.local), 3));
      pickGeom.computeBoundingSphere();
      pickBox.textContent = '';
      picks.forEach((q, i) => {
        let t = 'pick ' + (i + 1) + ' (' + q.layer + '): map x ' + fmt(q.map[0]) + ', y ' +
                fmt(q.map[1]) + ', z ' + fmt(q.map[2]) + ' m';
        if (q.crs) t += ' · ' + meta.crs.code + ' E ' + fmt(q.crs[0]) + ', N ' + fmt(q.crs[1]) +
                       ', h ' + fmt(q.crs[2]) + ' m';
        pickBox.appendChild(el('div', { class: 'pick' }, t));
      });
      if (picks.length === 2) {
        const d = [0, 1, 2].map((a) => picks[1].map[a] - picks[0].map[a]);
        api.lastDistance = Math.hypot(...d);
        pickBox.appendChild(el('div', { id: 'hm-distance' }, 'distance ' + fmt(api.lastDistance) +
          ' m (horizontal ' + fmt(Math.hypot(d[0], d[1])) + ' m, height ' + fmt(d[2]) + ' m)'));
      }
      redraw();
    }
    clear.addEventListener('click', () => { picks.length = 0; showPicks(); });
    let down = null;
    renderer.domElement.addEventListener('pointerdown', (e) => { down = [e.clientX, e.clientY]; });
    renderer.domElement.addEventListener('pointerup', (e) => {
      if (down && Math.hypot(e.clientX - down[0], e.clientY - down[1]) < 4) pickAt(e.clientX, e.clientY);
      down = null;
    });

    Object.assign(api, {
      pickAt,
      setColour: (mode) => { sel.value = mode; setColour(mode); },
      // Client coordinates of a map point (absolute, map frame).
      screenOf: (p) => {
        const v = new T.Vector3(...rel(p)).project(camera);
        const r = renderer.domElement.getBoundingClientRect();
        return { x: r.left + ((v.x + 1) / 2) * r.width, y: r.top + ((1 - v.y) / 2) * r.height };
      },
      // Looks at a map point from `distance` metres above and south of it.
      lookAt: (p, distance) => {
        const q = rel(p);
        controls.target.set(...q);
        camera.position.set(q[0], q[1] - 0.5 * distance, q[2] + 0.87 * distance);
        controls.update();
        render();
      },
      // A point of the map as drawn (absolute map frame): the k-th, in steps of 9973, of
      // those below the clipping height (on screen when looked at), for scripted picks.
      pointOf: (k) => {
        const P = layers.map.g.attributes.position;
        for (let i = 0, seen = 0; i < P.count; i += 9973) {
          if (P.getZ(i) < clipPlane.constant - 0.3 && seen++ === k) return [P.getX(i), P.getY(i), P.getZ(i)].map((v, a) => v + meta.origin[a]);
        }
        return null;
      },
      render,
      resetView,
      layers: () => Object.keys(layers),
    });
    resize();
    resetView();
    setColour(sel.value);
    render();
    status.textContent = '';
    api.ready = true;
  }

  (async () => {
    try { main(await DracoDecoderModule({ wasmBinary: bytesOf('hm-draco-wasm') })); } catch (e) { fail(e); }
  })();
})();
