/**
 * The side bar's Tweakpane panels, each in its section of index.html: the scene settings, the
 * particle inspector and the generators. main.ts calls mountPanels once; a new panel is made
 * here, in a new section of the side bar in index.html.
 */
import type { Tool } from '../interaction/editorController';
import type { GeneratedPick } from '../interaction/generatedPick';
import type { EditorDocument } from '../model/document';
import type { WeightMemory } from '../model/gradientWeights';
import type { History } from '../model/history';
import { GeneratorPanel } from './generatorPanel';
import { InspectorPanel } from './inspectorPanel';
import { ScenePanel, type ScenePanelOptions } from './scenePanel';

/** The sections of the side bar (index.html) that hold the panels, by id. */
const SECTIONS = { scene: 'scene-panel', inspector: 'inspector', generators: 'generators' };

function section(side: HTMLElement, id: string): HTMLElement {
  const found = side.querySelector<HTMLElement>(`#${id}`);
  if (!found) throw new Error(`missing #${id} in the side bar (index.html)`);
  return found;
}

/** What the panels need from the rest of the editor (the scene panel's options and more). */
export interface PanelWiring extends ScenePanelOptions {
  /** The gradient-template weights the inspector remembers per particle (autosaved). */
  readonly weights: WeightMemory;
  /** Switch the pointer tool (the generator panel's Draw curve, and after Finish curve). */
  setTool(tool: Tool): void;
  /** Hand over the drawn control points and empty the draft. */
  takeDraft(): number[][];
  /** The generated particle picked in the view (the inspector shows it read-only). */
  readonly pick?: GeneratedPick;
}

export interface MountedPanels {
  /** Add the drawn curve as a generator and go back to the select tool (Enter, Finish curve). */
  finishCurve(): void;
}

/** Mount the panels in the sections of `side` (the side bar). */
export function mountPanels(
  side: HTMLElement,
  doc: EditorDocument,
  history: History,
  wiring: PanelWiring,
): MountedPanels {
  const generators = new GeneratorPanel(section(side, SECTIONS.generators), doc, history, {
    onDrawCurve: () => wiring.setTool('curve'),
    onFinishCurve: () => finishCurve(),
    onError: wiring.onError,
    solvedOf: (key) => wiring.pick?.particlesOf(key) ?? [],
  });
  const finishCurve = () => {
    generators.addCurve(wiring.takeDraft());
    wiring.setTool('select');
  };
  new InspectorPanel(
    section(side, SECTIONS.inspector),
    doc,
    history,
    wiring.weights,
    wiring.pick ?? null,
  );
  new ScenePanel(section(side, SECTIONS.scene), doc, history, wiring);
  return { finishCurve };
}
