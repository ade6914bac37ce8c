import { expect, test } from '@playwright/test';

/**
 * /docs is served from the app's own files: with every request to another origin aborted (no
 * internet), Swagger UI still loads and lists the operations, without breaking the page's
 * Content-Security-Policy.
 */
test('the API docs load with the network cut off but for the app', async ({ page, baseURL }) => {
  const own = new URL(baseURL!).origin;
  const elsewhere: string[] = [];
  await page.route('**', (route) => {
    const url = route.request().url();
    if (new URL(url).origin === own) return route.continue();
    elsewhere.push(url);
    return route.abort('internetdisconnected');
  });
  await page.addInitScript(() => {
    const seen: string[] = [];
    Object.assign(window, { __cspViolations: seen });
    document.addEventListener('securitypolicyviolation', (e) =>
      seen.push(`${e.violatedDirective} ${e.blockedURI}`),
    );
  });

  const answer = await page.goto('/docs');
  expect(answer?.status()).toBe(200);
  expect(answer?.headers()['content-security-policy']).toContain("frame-ancestors 'none'");
  await expect(page.locator('.swagger-ui .info .title')).toContainText('Jetfield');
  const operations = page.locator('.opblock-summary-path');
  await expect(operations.filter({ hasText: /^\/api\/health$/ })).toBeVisible();
  await expect(operations.filter({ hasText: /^\/api\/presets$/ }).first()).toBeVisible();
  expect(await operations.count()).toBeGreaterThan(10);

  expect(elsewhere).toEqual([]);
  const violations = await page.evaluate(
    () => (window as unknown as { __cspViolations: string[] }).__cspViolations,
  );
  expect(violations).toEqual([]);
});
