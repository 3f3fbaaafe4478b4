// curvedfold's viewer: the folded model in 3D (three.js: orbit, zoom, pan), the crease
// pattern in 2D beside it, a slider over the frames of a motion, and the report panel.
// The data is the JSON in <script id="curvedfold-data">, written by curvedfold.exchange.html.
(function () {
  "use strict";
  const data = JSON.parse(document.getElementById("curvedfold-data").textContent);
  const COLOURS = data.colours;
  const frames = data.frames;
  const topology = (f) => frames[f].topology || frames[0].topology;

  // -- 3D ------------------------------------------------------------------------------------
  const holder = document.getElementById("view3d");
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setClearColor(0xfafafa, 1);
  holder.appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  const camera = new THREE.PerspectiveCamera(30, 1, 1, 100000);
  camera.up.set(0, 0, 1);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x8890a0, 1.6));
  const sun = new THREE.DirectionalLight(0xffffff, 1.6);
  scene.add(sun);
  const front = new THREE.MeshLambertMaterial({ color: COLOURS.front, side: THREE.FrontSide,
    polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1 });
  const back = new THREE.MeshLambertMaterial({ color: COLOURS.back, side: THREE.BackSide,
    polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1 });
  const lineMaterials = {};
  for (const key of Object.keys(COLOURS.lines)) {
    const c = COLOURS.lines[key];
    lineMaterials[key] = new THREE.LineBasicMaterial({ color: c.rgb, transparent: c.opacity < 1,
      opacity: c.opacity });
  }
  const model = new THREE.Group();
  scene.add(model);
  const geometry = new THREE.BufferGeometry();
  model.add(new THREE.Mesh(geometry, front), new THREE.Mesh(geometry, back));
  // creases as thin tubes (WebGL draws lines one pixel wide), rulings and outline as lines
  const TUBES = ["M", "V", "C"];
  const tubeGeometry = new THREE.CylinderGeometry(1, 1, 1, 6, 1, true);
  const tubeMaterials = {};
  for (const key of TUBES) tubeMaterials[key] = new THREE.MeshBasicMaterial({ color: COLOURS.lines[key].rgb });
  const tubes = {};
  const lines = {};
  for (const key of Object.keys(lineMaterials).filter((k) => !TUBES.includes(k))) {
    lines[key] = new THREE.LineSegments(new THREE.BufferGeometry(), lineMaterials[key]);
    lines[key].renderOrder = key === "F" ? 1 : 2;
    model.add(lines[key]);
  }
  const controls = new THREE.OrbitControls(camera, renderer.domElement);
  controls.enableDamping = false;
  controls.addEventListener("change", draw3d);

  function edgePositions(pos, edges) {
    const out = new Float32Array(edges.length * 3);
    for (let i = 0; i < edges.length; i++) {
      out.set(pos.subarray(edges[i] * 3, edges[i] * 3 + 3), i * 3);
    }
    return out;
  }

  function show3d(f) {
    const pos = new Float32Array(frames[f].positions);
    const topo = topology(f);
    geometry.setAttribute("position", new THREE.BufferAttribute(pos, 3));
    geometry.setIndex(topo.triangles);
    geometry.computeVertexNormals();
    geometry.computeBoundingSphere();
    for (const key of Object.keys(lines)) {
      const g = lines[key].geometry;
      g.setAttribute("position", new THREE.BufferAttribute(edgePositions(pos, topo.edges[key] || []), 3));
      g.computeBoundingSphere();
    }
    showTubes(pos, topo);
    draw3d();
  }

  function showTubes(pos, topo) {
    const radius = 0.0022 * data.size;
    const yAxis = new THREE.Vector3(0, 1, 0);
    const a = new THREE.Vector3(), b = new THREE.Vector3(), d = new THREE.Vector3();
    const q = new THREE.Quaternion(), m = new THREE.Matrix4(), s = new THREE.Vector3();
    for (const key of TUBES) {
      if (tubes[key]) { model.remove(tubes[key]); tubes[key].dispose(); delete tubes[key]; }
      const e = topo.edges[key] || [];
      if (!e.length) continue;
      const mesh = new THREE.InstancedMesh(tubeGeometry, tubeMaterials[key], e.length / 2);
      for (let i = 0; i < e.length / 2; i++) {
        a.fromArray(pos, e[2 * i] * 3);
        b.fromArray(pos, e[2 * i + 1] * 3);
        d.subVectors(b, a);
        const len = d.length();
        q.setFromUnitVectors(yAxis, len > 0 ? d.divideScalar(len) : yAxis);
        m.compose(a.add(b).multiplyScalar(0.5), q, s.set(radius, len + radius, radius));
        mesh.setMatrixAt(i, m);
      }
      mesh.instanceMatrix.needsUpdate = true;
      mesh.computeBoundingSphere();
      model.add(mesh);
      tubes[key] = mesh;
    }
  }

  function frameCamera() {
    const b = data.bounds;  // [xmin, ymin, zmin, xmax, ymax, zmax] over every frame
    const centre = new THREE.Vector3((b[0] + b[3]) / 2, (b[1] + b[4]) / 2, (b[2] + b[5]) / 2);
    const radius = Math.max(1e-3, Math.hypot(b[3] - b[0], b[4] - b[1], b[5] - b[2]) / 2);
    const dist = radius / Math.sin((camera.fov * Math.PI) / 360) * 1.05;
    const az = (-60 * Math.PI) / 180, el = (30 * Math.PI) / 180;
    camera.position.set(centre.x + dist * Math.cos(el) * Math.cos(az),
      centre.y + dist * Math.cos(el) * Math.sin(az), centre.z + dist * Math.sin(el));
    camera.near = dist / 100;
    camera.far = dist * 100;
    controls.target.copy(centre);
    controls.update();
  }

  function resize() {
    const w = Math.max(holder.clientWidth, 50), h = Math.max(holder.clientHeight, 50);
    renderer.setSize(w, h, false);
    renderer.domElement.style.width = w + "px";
    renderer.domElement.style.height = h + "px";
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
    draw3d();
  }

  function draw3d() {
    sun.position.copy(camera.position).add(new THREE.Vector3(0, 0, data.size));
    renderer.render(scene, camera);
  }

  // -- 2D crease pattern (SVG) ---------------------------------------------------------------
  const svg = document.getElementById("pattern");
  const NS = "http://www.w3.org/2000/svg";
  const b2 = data.bounds2d;  // [xmin, ymin, xmax, ymax] over every frame
  const pad = 0.03 * Math.max(b2[2] - b2[0], b2[3] - b2[1]);
  svg.setAttribute("viewBox", `${b2[0] - pad} ${-b2[3] - pad} ${b2[2] - b2[0] + 2 * pad} ${b2[3] - b2[1] + 2 * pad}`);
  const unit = Math.max(b2[2] - b2[0], b2[3] - b2[1]) / 400;  // about one screen pixel

  function show2d(f) {
    const p = frames[f].pattern;
    const topo = topology(f);
    while (svg.firstChild) svg.removeChild(svg.firstChild);
    const fill = document.createElementNS(NS, "path");
    let d = "";
    const t = topo.triangles;
    for (let i = 0; i < t.length; i += 3) {
      d += `M${p[2 * t[i]]} ${-p[2 * t[i] + 1]}L${p[2 * t[i + 1]]} ${-p[2 * t[i + 1] + 1]}L${p[2 * t[i + 2]]} ${-p[2 * t[i + 2] + 1]}Z`;
    }
    fill.setAttribute("d", d);
    fill.setAttribute("fill", COLOURS.front);
    fill.setAttribute("stroke", COLOURS.front);
    fill.setAttribute("stroke-width", String(unit * 0.5));
    svg.appendChild(fill);
    for (const key of ["F", "B", "C", "V", "M"]) {
      const e = topo.edges[key];
      if (!e || !e.length) continue;
      const c = COLOURS.lines[key];
      let path = "";
      for (let i = 0; i < e.length; i += 2) {
        path += `M${p[2 * e[i]]} ${-p[2 * e[i] + 1]}L${p[2 * e[i + 1]]} ${-p[2 * e[i + 1] + 1]}`;
      }
      const el = document.createElementNS(NS, "path");
      el.setAttribute("d", path);
      el.setAttribute("fill", "none");
      el.setAttribute("stroke", c.rgb);
      el.setAttribute("stroke-opacity", String(c.opacity));
      el.setAttribute("stroke-width", String(unit * c.width));
      el.setAttribute("stroke-linecap", "round");
      el.setAttribute("class", key);
      svg.appendChild(el);
    }
  }

  // -- report panel --------------------------------------------------------------------------
  const table = document.getElementById("report");

  function fmt(v) {
    if (typeof v === "number") {
      if (Number.isInteger(v)) return String(v);
      const a = Math.abs(v);
      return a !== 0 && (a < 1e-3 || a >= 1e5) ? v.toExponential(3) : v.toPrecision(4);
    }
    if (typeof v === "boolean") return v ? "yes" : "no";
    return String(v);
  }

  function showReport(f) {
    table.textContent = "";
    for (const [name, value] of frames[f].report) {
      const tr = document.createElement("tr");
      const th = document.createElement("th");
      const td = document.createElement("td");
      th.textContent = name;
      td.textContent = fmt(value);
      if (name === "verdict") td.className = value === "ok" ? "ok" : "fail";
      tr.append(th, td);
      table.appendChild(tr);
    }
  }

  // -- frames --------------------------------------------------------------------------------
  const slider = document.getElementById("frame");
  const label = document.getElementById("frame-label");
  const play = document.getElementById("play");
  slider.max = String(frames.length - 1);
  if (frames.length < 2) document.getElementById("frames").style.display = "none";

  function show(f) {
    slider.value = String(f);
    label.textContent = frames[f].label;
    show3d(f);
    show2d(f);
    showReport(f);
  }

  slider.addEventListener("input", () => show(Number(slider.value)));
  let timer = null;
  play.addEventListener("click", () => {
    if (timer) { clearInterval(timer); timer = null; play.textContent = "play"; return; }
    play.textContent = "stop";
    timer = setInterval(() => show((Number(slider.value) + 1) % frames.length), 150);
  });
  window.addEventListener("resize", resize);
  window.curvedfoldViewer = { show, frames: frames.length };  // for tests and scripting
  frameCamera();
  resize();
  show(0);
})();
