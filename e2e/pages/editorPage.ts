import { expect, type Locator, type Page } from '@playwright/test';

/** The editor page and its numeric probes (data-* on #viewport, window.__jetfield). */
export class EditorPage {
  readonly viewport: Locator;
  readonly canvas: Locator;
  readonly status: Locator;

  constructor(readonly page: Page) {
    this.viewport = page.getByTestId('viewport');
    this.canvas = this.viewport.locator('canvas');
    this.status = page.locator('#status');
  }

  async open(): Promise<void> {
    await this.page.goto('/');
    await expect(this.canvas).toBeVisible();
    await this.page.waitForFunction(() => window.__jetfield !== undefined);
  }

  /** Click the canvas at world point (x, y). */
  async clickWorld(x: number, y: number): Promise<void> {
    const [cx, cy] = await this.page.evaluate(([wx, wy]) => window.__jetfield!.worldToClient(wx, wy), [x, y]);
    await this.page.mouse.click(cx, cy);
  }

  async probe(name: 'lineCount' | 'vertexCount' | 'drawnSegments' | 'particleCount' | 'frames'): Promise<number> {
    return Number(await this.viewport.evaluate((el, key) => el.dataset[key] ?? 'NaN', name));
  }

  async scene() {
    return this.page.evaluate(() => window.__jetfield!.scene);
  }

  /** Segments the last server answer should draw: sum over lines of (points - 1). */
  async expectedSegments(): Promise<number> {
    return this.page.evaluate(() =>
      (window.__jetfield!.lastResult?.lines ?? []).reduce((n, l) => n + Math.max(0, l.points.length - 1), 0),
    );
  }

  async waitReady(): Promise<void> {
    await expect(this.status).toHaveAttribute('data-state', 'ready');
  }
}
