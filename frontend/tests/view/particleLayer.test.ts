import { DataTexture, Points, ShaderLib } from 'three';
import { describe, expect, it } from 'vitest';
import type { Particle } from '../../src/model/generated/scene';
import { dotsMaterial, ParticleLayer } from '../../src/view/particleLayer';

const particle = (id: string, x: number): Particle => ({
  id,
  position: [x, 0, 0],
  sigma: 0.5,
  order: 0,
  momentum: [1, 0, 0],
});

describe('ParticleLayer dots', () => {
  it('are one point set: generated particles first (smaller), the particles after, drawn over ' +
      'them', () => {
    const layer = new ParticleLayer();
    layer.set(
      [particle('a', 1), particle('b', 2)],
      new Set([1]),
      [particle('g1', -1), particle('g2', -2), particle('g3', -3)],
      3,
    );
    const sets = layer.object.children.filter((o): o is Points => o instanceof Points);
    expect(sets).toHaveLength(1);
    const geometry = sets[0].geometry;
    expect(Array.from(geometry.getAttribute('pointSize').array)).toEqual([7, 7, 7, 10, 10]);
    const x = geometry.getAttribute('position');
    expect([0, 1, 2, 3, 4].map((i) => x.getX(i))).toEqual([-1, -2, -3, 1, 2]);
    // the selected particle (index 1) is the last dot, orange
    const color = geometry.getAttribute('color');
    expect(color.getX(4)).toBeGreaterThan(color.getZ(4));
    expect(color.getX(3)).toBeLessThan(color.getZ(3));
    layer.dispose();
  });

  it('size each dot from its pointSize attribute, times the pixel ratio three.js puts in ' +
      '`size`', () => {
    const material = dotsMaterial(new DataTexture(new Uint8Array(4), 1, 1));
    const shader = {
      vertexShader: ShaderLib.points.vertexShader,
      fragmentShader: ShaderLib.points.fragmentShader,
      uniforms: {},
    };
    material.onBeforeCompile(shader as never, undefined as never);
    // a three.js whose points shader no longer sets gl_PointSize this way would draw every dot at 1
    // px
    expect(shader.vertexShader).toContain('attribute float pointSize;');
    expect(shader.vertexShader).toContain('gl_PointSize = pointSize * size;');
    expect(shader.vertexShader).not.toContain('gl_PointSize = size;');
    expect(material.size).toBe(1);
    material.dispose();
  });
});

describe('ParticleLayer glyph toggles and thinning', () => {
  const many = (n: number, prefix: string) =>
    Array.from({ length: n }, (_, i) => particle(`${prefix}${i}`, i));

  it('draws what is toggled off only for the selected and hovered particles', () => {
    const layer = new ParticleLayer();
    layer.set(many(5, 'p'), new Set([2]), many(3, 'g'), 2);
    expect(layer.drawn).toEqual({ dots: 8, bodies: 8, arrows: 8 });
    layer.setToggles({ dots: false, sigma: false, arrows: false });
    expect(layer.drawn).toEqual({ dots: 1, bodies: 1, arrows: 1 });
    layer.setEmphasis(4, 1); // a hovered particle and an inspected generated one
    expect(layer.drawn).toEqual({ dots: 3, bodies: 3, arrows: 3 });
    layer.setToggles({ dots: true, sigma: false, arrows: true });
    expect(layer.drawn).toEqual({ dots: 8, bodies: 3, arrows: 8 });
    layer.dispose();
  });

  it('past a few hundred particles draws small dots only, discs and arrows where emphasised',
    () => {
      const layer = new ParticleLayer();
      layer.set(many(200, 'p'), new Set([7]), many(200, 'g'), 2);
      expect(layer.drawn).toEqual({ dots: 400, bodies: 1, arrows: 1 });
      const sizes = Array.from(
        layer.object.children
          .filter((o): o is Points => o instanceof Points)[0]
          .geometry.getAttribute('pointSize').array,
      );
      expect(Math.max(...sizes.slice(0, 200))).toBeLessThan(7);
      expect(sizes[200 + 7]).toBe(10); // the selected one keeps its size
      layer.set(many(100, 'p'), new Set(), many(100, 'g'), 2);
      expect(layer.drawn).toEqual({ dots: 200, bodies: 200, arrows: 200 });
      layer.dispose();
    });
});
