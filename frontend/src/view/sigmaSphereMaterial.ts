/**
 * The 3D sigma glyph: a disc of radius sigma that always faces the camera (the outline a sphere
 * has from anywhere), faintly filled with a brighter rim. Drawn instanced on a unit
 * CircleGeometry whose instance matrices hold each particle's position and sigma.
 *
 * It replaced a wireframe sphere (SphereGeometry 16 x 12): some 500 edges per particle, which on
 * a CPU rasteriser cost more than all the other glyphs together (a page probe of the tornado
 * preset on SwiftShader: about 6 ms of a 29 ms frame for 8 particles, README "Dragging in the
 * editor"), and grew with every particle of a projected field. A facing disc is the 2D glyph's
 * 48 triangles whatever the view.
 */
import { Color, ShaderMaterial } from 'three';

const vertexShader = /* glsl */ `
varying float vRadial;
void main() {
  // centre and uniform scale (sigma) from the instance, the disc laid out in view space
  vec4 centre = modelViewMatrix * instanceMatrix * vec4(0.0, 0.0, 0.0, 1.0);
  float radius = length(instanceMatrix[0].xyz);
  centre.xy += position.xy * radius;
  vRadial = length(position.xy);
  gl_Position = projectionMatrix * centre;
}
`;

const fragmentShader = /* glsl */ `
uniform vec3 color;
uniform float fill;
uniform float rim;
varying float vRadial;
void main() {
  // colour already in the output's sRGB encoding (sigmaSphereMaterial): no per-fragment encode
  gl_FragColor = vec4(color, fill + rim * smoothstep(0.8, 1.0, vRadial));
}
`;

/** Opacity inside the disc, and added at its edge (the sphere's silhouette). */
const FILL = 0.05;
const RIM = 0.22;

/**
 * The viewport draws to sRGB (three.js's default output), and a constant colour needs no encoding
 * per fragment: the uniform holds `hex` in sRGB already, the same pixels for less work where the
 * discs cover much of a 3D view. A page probe of the tornado preset on SwiftShader at the drag's
 * 366 x 326 buffer (2026-12-21): the discs 1.4 ms of a 4.2 ms frame, 0.3 ms less without the
 * encode.
 */
export function sigmaSphereMaterial(hex: number): ShaderMaterial {
  return new ShaderMaterial({
    uniforms: {
      color: { value: new Color(hex).convertLinearToSRGB() },
      fill: { value: FILL },
      rim: { value: RIM },
    },
    vertexShader,
    fragmentShader,
    transparent: true,
    depthWrite: false,
  });
}
