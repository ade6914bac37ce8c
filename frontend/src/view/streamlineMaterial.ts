/**
 * The streamlines' material: vertex colours, moving dashes that show the direction of u, and in
 * 3D a depth cue. One shader for all of it, so the lines stay one draw call.
 *
 * Dashes: each vertex carries its arc length along its line, which grows in the direction of u.
 * The brightness rises along every dash period to a bright head and drops to a dim tail, so a
 * still frame shows the direction too; moving the phase slides the heads downstream.
 *
 * Depth cue: fragments fade toward the background from the near side of the box to its far side
 * (the range is set per frame from the camera), so the front of a funnel reads over its back.
 */
import { Color, ShaderMaterial } from 'three';
import { VIEW_BACKGROUND } from './colormap';

const vertexShader = /* glsl */ `
attribute float arc;
varying vec3 vColor;
varying float vArc;
varying float vDepth;
void main() {
  vColor = color;
  vArc = arc;
  vec4 view = modelViewMatrix * vec4(position, 1.0);
  vDepth = -view.z;
  gl_Position = projectionMatrix * view;
}
`;

const fragmentShader = /* glsl */ `
uniform vec3 background;
uniform float dashes;
uniform float period;
uniform float phase;
uniform float dimmest;
uniform vec2 depthRange;
uniform float farthest;
varying vec3 vColor;
varying float vArc;
varying float vDepth;
void main() {
  float keep = 1.0;
  if (dashes > 0.5) keep = mix(dimmest, 1.0, fract((vArc - phase) / period));
  if (depthRange.y > depthRange.x) {
    float far = clamp((vDepth - depthRange.x) / (depthRange.y - depthRange.x), 0.0, 1.0);
    keep *= mix(1.0, farthest, far);
  }
  gl_FragColor = vec4(mix(background, vColor, keep), 1.0);
  #include <colorspace_fragment>
}
`;

export interface DashStyle {
  /** World length of one dash (head to head). */
  readonly period: number;
  /** How far the heads have moved downstream (world units, any value: taken modulo period). */
  readonly phase: number;
}

export class StreamlineMaterial extends ShaderMaterial {
  constructor() {
    super({
      vertexShader,
      fragmentShader,
      vertexColors: true,
      uniforms: {
        background: { value: new Color(VIEW_BACKGROUND) },
        dashes: { value: 0 },
        period: { value: 1 },
        phase: { value: 0 },
        dimmest: { value: 0.22 },
        depthRange: { value: [0, 0] },
        farthest: { value: 0.3 },
      },
    });
  }

  /** Dashes on (a style) or off (null: solid lines). */
  setDashes(style: DashStyle | null): void {
    this.uniforms.dashes.value = style ? 1 : 0;
    if (!style) return;
    this.uniforms.period.value = style.period;
    this.uniforms.phase.value = style.phase % style.period;
  }

  /** Fade from camera distance `near` to `far` (far = near: no depth cue). */
  setDepthRange(near: number, far: number): void {
    this.uniforms.depthRange.value = [near, far];
  }
}
