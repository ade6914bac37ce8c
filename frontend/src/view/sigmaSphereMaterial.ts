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
  gl_FragColor = vec4(color, fill + rim * smoothstep(0.8, 1.0, vRadial));
  #include <colorspace_fragment>
}
`;

/** Opacity inside the disc, and added at its edge (the sphere's silhouette). */
const FILL = 0.05;
const RIM = 0.22;

export function sigmaSphereMaterial(hex: number): ShaderMaterial {
  return new ShaderMaterial({
    uniforms: { color: { value: new Color(hex) }, fill: { value: FILL }, rim: { value: RIM } },
    vertexShader,
    fragmentShader,
    transparent: true,
    depthWrite: false,
  });
}
