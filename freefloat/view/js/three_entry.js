// The one entry point esbuild bundles (build/setup.sh): three.js and the OrbitControls addon as a
// single IIFE script that defines the global THREE, so that replay.html needs no module loading
// (an inline module cannot import from another file of a page opened from disk).
export * from "three";
export { OrbitControls } from "three/addons/controls/OrbitControls.js";
