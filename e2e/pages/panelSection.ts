import { expect, type Locator, type Page } from '@playwright/test';

const exact = (text: string) => new RegExp(`^${text.replace(/[.*+?^${}()|[\]\\]/g, '\\$&')}$`);

/** One Tweakpane panel of the side bar (#scene-panel, #generators, #inspector), by field label. */
export class PanelSection {
  readonly root: Locator;

  constructor(readonly page: Page, id: string) {
    this.root = page.locator(`#${id}`);
  }

  field(label: string): Locator {
    return this.root
      .locator('.tp-lblv')
      .filter({ has: this.page.locator('.tp-lblv_l', { hasText: exact(label) }) })
      .first();
  }

  /** Type a number into the field's text box and commit it (Enter). */
  async setNumber(label: string, value: number): Promise<void> {
    const input = this.field(label).locator('input.tp-txtv_i');
    await input.fill(String(value));
    await input.press('Enter');
    await input.blur();
  }

  async choose(label: string, option: string): Promise<void> {
    await this.field(label).locator('select').selectOption({ label: option });
  }

  async check(label: string, on = true): Promise<void> {
    // Tweakpane hides the input and draws its own box inside the <label>
    const field = this.field(label);
    const box = field.locator('input[type=checkbox]');
    if ((await box.isChecked()) !== on) await field.locator('label').click();
    await expect(box).toBeChecked({ checked: on });
  }

  async button(title: string): Promise<void> {
    await this.root.getByRole('button', { name: title, exact: true }).click();
  }

  async expectField(label: string): Promise<void> {
    await expect(this.field(label)).toBeVisible();
  }
}
