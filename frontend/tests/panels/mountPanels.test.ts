// @vitest-environment jsdom
import { afterEach, describe, expect, it } from 'vitest';
import type { Tool } from '../../src/interaction/editorController';
import { EditorDocument, emptyScene } from '../../src/model/document';
import { WeightMemory } from '../../src/model/gradientWeights';
import { History } from '../../src/model/history';
import { mountPanels } from '../../src/panels';

function setup(draft: number[][]) {
  const doc = new EditorDocument(emptyScene(2));
  const history = new History();
  const side = document.body.appendChild(document.createElement('aside'));
  const section = (id: string) => {
    const el = side.appendChild(document.createElement('section'));
    el.id = id;
    return el;
  };
  const roots = {
    scene: section('scene-panel'),
    inspector: section('inspector'),
    generators: section('generators'),
  };
  const tools: Tool[] = [];
  const errors: string[] = [];
  const noop = () => undefined;
  const panels = mountPanels(side, doc, history, {
    weights: new WeightMemory(),
    setTool: (tool) => tools.push(tool),
    takeDraft: () => draft,
    onNew: noop,
    onPlaneZ: noop,
    onShowFrames: noop,
    onError: (message) => errors.push(message),
  });
  return { doc, roots, tools, errors, panels };
}

afterEach(() => document.body.replaceChildren());

describe('mountPanels', () => {
  it('fills the three sections of the side bar', () => {
    const { roots } = setup([]);
    expect(roots.scene.getAttribute('aria-label')).toBe('scene settings');
    expect(roots.inspector.getAttribute('aria-label')).toBe('particle inspector');
    expect(roots.generators.getAttribute('aria-label')).toBe('generators');
  });

  it('finishCurve adds the drawn curve as a generator and goes back to the select tool', () => {
    const { doc, tools, panels } = setup([
      [-1, 0],
      [1, 0.5],
    ]);
    panels.finishCurve();
    expect(doc.scene.elements).toHaveLength(1);
    expect(doc.scene.elements[0]).toMatchObject({
      type: 'curve',
      controlPoints: [
        [-1, 0],
        [1, 0.5],
      ],
    });
    expect(tools).toEqual(['select']);
  });

  it('refuses a curve of fewer than two points with a message', () => {
    const { doc, errors, panels } = setup([[0, 0]]);
    panels.finishCurve();
    expect(doc.scene.elements).toHaveLength(0);
    expect(errors[0]).toMatch(/^a curve needs at least 2 control points/);
  });
});
