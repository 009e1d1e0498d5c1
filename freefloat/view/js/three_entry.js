// The one entry point esbuild bundles (build/setup.sh): three.js and the addons the replay uses
// (OrbitControls; Line2 for trails wider than WebGL's one-pixel lines) as a single IIFE script
// that defines the global THREE, so that replay.html needs no module loading (an inline module
// cannot import from another file of a page opened from disk).
export * from "three";
export { OrbitControls } from "three/addons/controls/OrbitControls.js";
export { Line2 } from "three/addons/lines/Line2.js";
export { LineGeometry } from "three/addons/lines/LineGeometry.js";
export { LineMaterial } from "three/addons/lines/LineMaterial.js";
