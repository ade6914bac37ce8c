import { describe, expect, it } from 'vitest';
import { sigmaSphereMaterial } from '../../src/view/sigmaSphereMaterial';

describe('sigmaSphereMaterial', () => {
  it('draws the colour it is given: sRGB in the uniform, encoded by nothing else', () => {
    const material = sigmaSphereMaterial(0x6f8fbf);
    const { r, g, b } = material.uniforms.color.value;
    [r, g, b].forEach((c, i) =>
      expect(Math.abs(c - [0x6f, 0x8f, 0xbf][i] / 255)).toBeLessThan(1e-4),
    ); // float round trip of the sRGB decode
    // three.js's output encode on top would draw it lighter than 0x6f8fbf
    expect(material.fragmentShader).not.toMatch(/colorspace_fragment|linearToOutputTexel/);
    expect(material.transparent).toBe(true);
  });
});
