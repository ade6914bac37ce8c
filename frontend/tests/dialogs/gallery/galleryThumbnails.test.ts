// @vitest-environment jsdom
import { describe, expect, it, vi } from 'vitest';
import { json, VECTOR_SCENE } from '../fixtures';
import { found, mount } from '../harness';

const item = (slug: string) => ({
  slug,
  name: slug,
  description: '',
  dim: 2,
  tags: ['2d'],
  sceneUrl: `/api/gallery/${slug}`,
  thumbnailUrl: `/api/gallery/${slug}/thumbnail.png`,
});

describe('gallery thumbnails', () => {
  it('show a spinner until the image loads, and say so when it cannot', async () => {
    const { root, mounted } = mount(
      { 'GET /api/gallery': () => json(200, { items: [item('a'), item('b')] }) },
      VECTOR_SCENE,
    );
    mounted.openGallery();
    await vi.waitFor(() => found(root, '[data-slug="b"]'));
    const frame = (slug: string) =>
      root.querySelector<HTMLElement>(`[data-slug="${slug}"] .jf-thumb`)!;
    for (const slug of ['a', 'b']) {
      expect(frame(slug).dataset.state).toBe('loading');
      expect(frame(slug).getAttribute('aria-busy')).toBe('true');
      expect(frame(slug).textContent).toBe('Loading preview…');
    }
    frame('a').querySelector('img')!.dispatchEvent(new Event('load'));
    frame('b').querySelector('img')!.dispatchEvent(new Event('error'));
    expect(frame('a').dataset.state).toBe('loaded');
    expect(frame('a').hasAttribute('aria-busy')).toBe(false);
    expect(frame('a').textContent).toBe('');
    expect(frame('b').dataset.state).toBe('failed');
    expect(frame('b').textContent).toBe('No preview');
  });
});
