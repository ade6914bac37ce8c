import { expect, test } from '@playwright/test';
import { DialogsPage } from './pages/dialogs';
import { EditorPage } from './pages/editorPage';

/**
 * The editor under the app's Content-Security-Policy: its script, Tweakpane's injected styles,
 * the WebGL viewport, the dialogs and the live session (a WebSocket on the page's own origin,
 * allowed by connect-src 'self') work, and the browser reports no violation.
 */
test('the editor, its dialogs and the session run without a policy violation', async ({
  page,
}) => {
  await page.addInitScript(() => {
    const seen: string[] = [];
    Object.assign(window, { __cspViolations: seen });
    document.addEventListener('securitypolicyviolation', (e) =>
      seen.push(`${e.violatedDirective} ${e.blockedURI}`),
    );
  });
  const editor = new EditorPage(page);
  const answer = page.waitForResponse((r) => new URL(r.url()).pathname === '/');
  await editor.open({ gallery: true });
  const headers = (await answer).headers();
  expect(headers['content-security-policy']).toContain("script-src 'self';");
  expect(headers['x-content-type-options']).toBe('nosniff');
  expect(headers['x-frame-options']).toBe('DENY');

  const dialogs = new DialogsPage(page);
  await dialogs.dismissGallery();
  await editor.tool('Add');
  await editor.clickWorld(-1, 0);
  await editor.clickWorld(1, 0.5);
  await editor.waitReady();
  expect(await editor.expectedSegments()).toBeGreaterThan(0);
  await dialogs.openExport();
  await dialogs.exporter.getByRole('button', { name: 'Close Export' }).click();
  await dialogs.toolbar('Presets').click();
  await expect(dialogs.presets).toBeVisible();

  const violations = await page.evaluate(
    () => (window as unknown as { __cspViolations: string[] }).__cspViolations,
  );
  expect(violations).toEqual([]);
});
