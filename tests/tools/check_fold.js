// Read FOLD files with the FOLD library (npm package "fold") and check them: every frame's
// faces are the faces FOLD.convert finds from its edges and 2D coordinates, and the largest
// length change of any face's edges and diagonals between the 2D and 3D coordinates.
// Usage: node check_fold.js FILE...   Prints one JSON line per file.
const FOLD = require("fold");
const fs = require("fs");
function frameOf(fold, i) {
  if (i === 0) return JSON.parse(JSON.stringify(fold));
  const fr = fold.file_frames[i - 1];
  const base = fr.frame_inherit ? JSON.parse(JSON.stringify(fold)) : {};
  delete base.file_frames;
  return Object.assign(base, JSON.parse(JSON.stringify(fr)));
}
for (const file of process.argv.slice(2)) {
  const fold = JSON.parse(fs.readFileSync(file, "utf8"));
  const n = 1 + (fold.file_frames || []).length;
  let worst = 0, faceMismatch = 0;
  for (let i = 0; i < n; i++) {
    const fr = frameOf(fold, i);
    const flat = JSON.parse(JSON.stringify(fr));
    if (i > 0) flat.vertices_coords = fr["curvedfold:vertices_coords_2d"] || fold.vertices_coords;
    const ours = new Set(flat.faces_vertices.map(f => [...f].sort((a, b) => a - b).join(",")));
    delete flat.faces_vertices; delete flat.vertices_vertices;
    FOLD.convert.edges_vertices_to_vertices_vertices_sorted(flat);
    FOLD.convert.vertices_vertices_to_faces_vertices(flat);
    const theirs = flat.faces_vertices.map(f => [...f].sort((a, b) => a - b).join(","));
    const missing = [...ours].filter(f => !theirs.includes(f)).length;
    faceMismatch += missing;
    if (i > 0) {
      const p2 = flat.vertices_coords, p3 = fr.vertices_coords;
      for (const f of fr.faces_vertices) for (let a = 0; a < f.length; a++) for (let b = a + 1; b < f.length; b++) {
        const d2 = Math.hypot(p2[f[a]][0] - p2[f[b]][0], p2[f[a]][1] - p2[f[b]][1]);
        const d3 = Math.hypot(p3[f[a]][0] - p3[f[b]][0], p3[f[a]][1] - p3[f[b]][1], p3[f[a]][2] - p3[f[b]][2]);
        worst = Math.max(worst, Math.abs(d2 - d3));
      }
    }
  }
  console.log(JSON.stringify({file, frames: n, faces_not_found: faceMismatch, worst_isometry: worst}));
}
