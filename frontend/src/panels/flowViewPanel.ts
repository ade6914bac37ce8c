/**
 * The Flow view panel: how the flow is drawn over the streamlines (model/flowViewSettings.ts,
 * drawn by view/flowView.ts): the lines' colouring, direction dashes and their animation, the
 * scalar slice under the lines, the tracers' trails and, in 3D, the depth cue. The choices follow
 * the scene's dimension (2D has no z components; its vorticity is signed).
 */
import { Pane } from 'tweakpane';
import type { EditorDocument } from '../model/document';
import { coloringsFor, SLICE_SCALARS } from '../model/flowScalars';
import type { FlowViewSettings, FlowViewState } from '../model/flowViewSettings';
import { bind } from './paneTools';

const COLORING_TIPS: Record<2 | 3, string> = {
  2: 'Colour of the streamlines: speed, signed vorticity ω = ∂uy/∂x − ∂ux/∂y (blue clockwise, ' +
    'red counter-clockwise) or a velocity component',
  3: 'Colour of the streamlines: speed, vorticity |ω| or one of its components, or a velocity ' +
    'component',
};

export class FlowViewPanel {
  private pane: Pane | null = null;
  private dim: 2 | 3 | 0 = 0;
  private syncing = false;
  private readonly params: { -readonly [K in keyof FlowViewState]: FlowViewState[K] };
  private readonly stops: (() => void)[] = [];

  constructor(
    private readonly container: HTMLElement,
    private readonly doc: EditorDocument,
    private readonly settings: FlowViewSettings,
  ) {
    this.params = { ...settings.state };
    this.stops.push(
      doc.events.on('changed', ({ scene }) => {
        if (scene.dim !== this.dim) this.build();
      }),
      settings.events.on('changed', (state) => {
        Object.assign(this.params, state);
        this.syncing = true;
        try {
          this.pane?.refresh();
        } finally {
          this.syncing = false;
        }
      }),
    );
    this.build();
  }

  dispose(): void {
    for (const stop of this.stops) stop();
    this.pane?.dispose();
  }

  private build(): void {
    this.pane?.dispose();
    const dim = this.doc.scene.dim;
    this.dim = dim;
    const pane = new Pane({ container: this.container, title: 'Flow view' });
    this.pane = pane;
    const p = this.params;
    const sync = () => this.syncing;
    const set = (change: Partial<FlowViewState>) => this.settings.set(change);
    const colorings = coloringsFor(dim);
    bind(
      pane,
      p,
      'coloring',
      {
        label: 'colour lines by',
        options: Object.fromEntries(colorings.map((c) => [c, c])),
        tooltip: COLORING_TIPS[dim],
      },
      (coloring) => set({ coloring }),
      sync,
    );
    bind(
      pane,
      p,
      'dashes',
      {
        label: 'direction dashes',
        tooltip: 'Dashes along the lines, brightest at their downstream end: the direction of u',
      },
      (dashes) => set({ dashes }),
      sync,
    );
    bind(
      pane,
      p,
      'animate',
      {
        label: 'animate dashes',
        tooltip:
          'The dashes move downstream while the page is idle (they stop while you drag, while ' +
          'the tab is hidden, when the system asks for reduced motion, and after a while ' +
          'without input, until the pointer moves again); off, the view is drawn only when ' +
          'something changes',
      },
      (animate) => set({ animate }),
      sync,
    );
    const plane = dim === 3 ? 'the drawing plane' : 'the box';
    bind(
      pane,
      p,
      'slice',
      {
        label: 'scalar slice',
        options: Object.fromEntries(SLICE_SCALARS.map((s) => [s, s])),
        tooltip: `A scalar of the field on ${plane}, drawn as an image under the lines`,
      },
      (slice) => set({ slice }),
      sync,
    );
    bind(
      pane,
      p,
      'trails',
      { label: 'tracer trails', tooltip: 'The tracer dots leave fading trails of their path' },
      (trails) => set({ trails }),
      sync,
    );
    if (dim === 3)
      bind(
        pane,
        p,
        'depthCue',
        {
          label: 'depth cue',
          tooltip: 'Lines fade toward the background with distance, so near reads over far',
        },
        (depthCue) => set({ depthCue }),
        sync,
      );
  }
}
