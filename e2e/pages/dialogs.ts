import { expect, type Download, type Locator, type Page } from '@playwright/test';

/** A scene file to import (setInputFiles payload). */
export function sceneFile(
  name: string,
  scene: unknown,
): { name: string; mimeType: string; buffer: Buffer } {
  return { name, mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(scene)) };
}

/**
 * The dialogs of frontend/src/dialogs: toolbar, message line, gallery, presets, save, share and
 * export.
 */
export class DialogsPage {
  readonly message: Locator;
  readonly gallery: Locator;
  readonly presets: Locator;
  readonly save: Locator;
  readonly share: Locator;
  readonly exporter: Locator;

  constructor(readonly page: Page) {
    this.message = page.getByTestId('dialogs-message');
    this.gallery = page.getByTestId('gallery-dialog');
    this.presets = page.getByTestId('presets-dialog');
    this.save = page.getByTestId('save-dialog');
    this.share = page.getByTestId('share-dialog');
    this.exporter = page.getByTestId('export-dialog');
  }

  toolbar(
    name:
      'Gallery' | 'Presets' | 'Save' | 'Share' | 'Import' | 'Download .jetfield.json' | 'Export',
  ): Locator {
    return this.page
      .getByRole('navigation', { name: 'Presets and files' })
      .getByRole('button', { name, exact: true });
  }

  /** Close the start gallery if the editor opened it. */
  async dismissGallery(): Promise<void> {
    if (await this.gallery.isVisible()) {
      await this.gallery.getByRole('button', { name: 'Close Gallery' }).click();
    }
    await expect(this.gallery).toBeHidden();
  }

  async importFile(file: { name: string; mimeType: string; buffer: Buffer }): Promise<void> {
    await this.page.getByTestId('import-file').setInputFiles(file);
  }

  /** Drop a file onto the page (a real DataTransfer holding a File). */
  async dropFile(name: string, text: string): Promise<void> {
    const transfer = await this.page.evaluateHandle(
      ([fileName, body]) => {
        const data = new DataTransfer();
        data.items.add(new File([body], fileName, { type: 'application/json' }));
        return data;
      },
      [name, text] as const,
    );
    await this.page.dispatchEvent('body', 'drop', { dataTransfer: transfer });
  }

  async saveNew(fields: {
    name: string;
    description?: string;
    tags?: string;
    author?: string;
  }): Promise<void> {
    await this.toolbar('Save').click();
    await this.save.getByLabel('Name').fill(fields.name);
    await this.save.getByLabel('Description').fill(fields.description ?? '');
    await this.save.getByLabel('Tags').fill(fields.tags ?? '');
    await this.save.getByLabel('Author').fill(fields.author ?? '');
    await this.save.getByRole('button', { name: 'Save as new preset' }).click();
    await expect(this.message).toContainText('version 1');
    await expect(this.save).toBeHidden();
  }

  async saveVersion(): Promise<void> {
    await this.toolbar('Save').click();
    await this.save.getByRole('button', { name: 'Save as new version' }).click();
    await expect(this.save).toBeHidden();
  }

  /** The absolute /p/<id> link of the open preset, from the Share dialog. */
  async shareLink(): Promise<string> {
    await this.toolbar('Share').click();
    const value = await this.share.getByTestId('share-link').inputValue();
    await this.share.getByRole('button', { name: 'Close Share' }).click();
    return value;
  }

  /** Open the library, filtered by name, and return the row of `name`. */
  async presetRow(name: string): Promise<Locator> {
    if (!(await this.presets.isVisible())) await this.toolbar('Presets').click();
    await this.presets.getByLabel('Search').fill(name);
    const row = this.presets
      .getByTestId('preset-row')
      .filter({ has: this.page.locator('[data-testid="preset-name"]', { hasText: name }) });
    await expect(row).toHaveCount(1);
    return row;
  }

  async openExport(): Promise<void> {
    await this.toolbar('Export').click();
    await expect(this.exporter.getByLabel('Target')).toBeEnabled();
  }

  async setResolution(values: number[]): Promise<void> {
    for (const [i, value] of values.entries()) {
      await this.exporter.getByLabel(`Resolution ${'xyz'[i]}`).fill(String(value));
    }
  }

  /**
   * Click the field export's button ("Export", or "Export (background job)" for a large grid;
   * not the sequence or deformed-frame exports) and wait for the browser download.
   */
  async exportAndDownload(): Promise<Download> {
    const download = this.page.waitForEvent('download');
    await this.exporter.getByRole('button', { name: /^Export( \(background job\))?$/ }).click();
    return download;
  }
}
