import { expect, type Locator, type Page } from '@playwright/test';
import { PanelSection } from './panelSection';

/** The editor page and its numeric probes (data-* on #viewport, window.__jetfield). */
export class EditorPage {
  readonly viewport: Locator;
  readonly canvas: Locator;
  readonly status: Locator;
  readonly report: Locator;
  readonly scenePanel: PanelSection;
  readonly generators: PanelSection;
  readonly inspector: PanelSection;

  constructor(readonly page: Page) {
    this.viewport = page.getByTestId('viewport');
    this.canvas = this.viewport.locator('canvas');
    this.status = page.locator('#status');
    this.report = page.locator('#report');
    this.scenePanel = new PanelSection(page, 'scene-panel');
    this.generators = new PanelSection(page, 'generators');
    this.inspector = new PanelSection(page, 'inspector');
  }

  /**
   * Load the editor. Unless `gallery` is set, an empty autosave is seeded first (once per test)
   * so the start-up gallery stays closed and the canvas takes the clicks. Unless `flowDefaults`
   * is set, the Flow view's "animate dashes" starts off (once per test; it is on by default): a
   * known state for the tests that count the frames drawn at rest (render on demand), which the
   * moving dashes would draw in; the dashes' own tests turn it on or ask for the defaults.
   */
  async open(options: { gallery?: boolean; flowDefaults?: boolean } = {}): Promise<void> {
    if (!options.flowDefaults) {
      await this.page.addInitScript(() => {
        if (localStorage.getItem('jetfield.flowView') === null)
          localStorage.setItem('jetfield.flowView', JSON.stringify({ animate: false }));
      });
    }
    if (!options.gallery) {
      await this.page.addInitScript(() => {
        if (localStorage.getItem('jetfield.scene') !== null) return;
        const scene = {
          schemaVersion: 1,
          dim: 2,
          kernel: { a: 1 },
          bounds: { min: [-3, -2], max: [3, 2] },
          particles: [],
          elements: [],
        };
        localStorage.setItem('jetfield.scene', JSON.stringify(scene));
      });
    }
    await this.page.goto('/');
    await expect(this.canvas).toBeVisible();
    await this.page.waitForFunction(() => window.__jetfield !== undefined);
  }

  /** Client coordinates of world point (x, y[, z]). */
  async client(x: number, y: number, z?: number): Promise<[number, number]> {
    return this.page.evaluate(
      ([wx, wy, wz]) => window.__jetfield!.worldToClient(wx, wy, wz ?? undefined),
      [x, y, z ?? null] as const,
    );
  }

  /** Click the canvas at world point (x, y[, z]). */
  async clickWorld(x: number, y: number, z?: number): Promise<void> {
    const [cx, cy] = await this.client(x, y, z);
    await this.page.mouse.click(cx, cy);
  }

  /**
   * Put the pointer on the 3D move gizmo's centre handle at world point (x, y, z): from a pixel
   * off, so that TransformControls sees a hover and lights the handle a press will drag.
   * Returns the handle's client point.
   */
  async hoverGizmo(x: number, y: number, z: number): Promise<[number, number]> {
    const [cx, cy] = await this.client(x, y, z);
    await this.page.mouse.move(cx + 1, cy + 1);
    await this.page.mouse.move(cx, cy);
    return [cx, cy];
  }

  /** Press at one world point, move in steps, release at another (a drag). */
  async dragWorld(from: [number, number], to: [number, number]): Promise<void> {
    const [ax, ay] = await this.client(...from);
    const [bx, by] = await this.client(...to);
    await this.page.mouse.move(ax, ay);
    await this.page.mouse.down();
    await this.page.mouse.move(bx, by, { steps: 8 });
    await this.page.mouse.up();
  }

  async tool(name: 'Select' | 'Add' | 'Curve'): Promise<void> {
    await this.page
      .getByRole('toolbar', { name: 'tools' })
      .getByRole('button', { name, exact: true })
      .click();
  }

  async newScene(dim: 2 | 3): Promise<void> {
    await this.scenePanel.button(`New ${dim}D scene`);
    await expect(this.viewport).toHaveAttribute('data-dim', String(dim));
  }

  async maxDivergence(): Promise<number> {
    return Number(await this.report.getAttribute('data-max-divergence'));
  }

  async lastSolve() {
    return this.page.evaluate(() => window.__jetfield!.lastSolve);
  }

  async probe(
    name: 'lineCount' | 'vertexCount' | 'drawnSegments' | 'particleCount' | 'frames' | 'drawCalls',
  ): Promise<number> {
    return Number(await this.viewport.evaluate((el, key) => el.dataset[key] ?? 'NaN', name));
  }

  async scene() {
    return this.page.evaluate(() => window.__jetfield!.scene);
  }

  /** Segments the last server answer should draw: sum over lines of (points - 1). */
  async expectedSegments(): Promise<number> {
    return this.page.evaluate(() =>
      (window.__jetfield!.lastResult?.lines ?? []).reduce(
        (n, l) => n + Math.max(0, l.points.length - 1),
        0,
      ),
    );
  }

  /**
   * Resolve after `count` of the page's animation frames: the viewport draws in them (a render
   * requested before this call is drawn in the first), so counting them shows what was drawn.
   */
  async animationFrames(count: number): Promise<void> {
    await this.page.evaluate(
      (n) =>
        new Promise<void>((done) => {
          const tick = (left: number) => {
            if (left === 0) done();
            else requestAnimationFrame(() => tick(left - 1));
          };
          tick(n);
        }),
      count,
    );
  }

  /** Wait for the live session's `done` (3D scenes trace longer: pass a larger timeout). */
  async waitReady(timeout?: number): Promise<void> {
    await expect(this.status).toHaveAttribute(
      'data-state',
      'ready',
      timeout ? { timeout } : undefined,
    );
  }
}
