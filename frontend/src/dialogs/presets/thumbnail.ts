/**
 * Thumbnails for saved presets: the editor's canvas capture (a PNG data URL), scaled down to at
 * most THUMBNAIL_WIDTH pixels wide so it stays far below the server's PNG size limit.
 */

export const THUMBNAIL_WIDTH = 320;
/** Data URLs longer than this are dropped when they cannot be scaled (the server takes 256 kB). */
export const MAX_THUMBNAIL_CHARS = 300_000;

function loadImage(doc: Document, src: string): Promise<HTMLImageElement> {
  return new Promise((resolve, reject) => {
    const image = doc.createElement('img');
    image.onload = () => resolve(image);
    image.onerror = () => reject(new Error('the capture is not an image'));
    image.src = src;
  });
}

/** A PNG data URL at most `width` pixels wide, or null when there is no usable capture. */
export async function shrinkThumbnail(
  doc: Document,
  dataUrl: string | null,
  width: number = THUMBNAIL_WIDTH,
): Promise<string | null> {
  if (dataUrl === null || !dataUrl.startsWith('data:image/png;base64,')) return null;
  try {
    const image = await loadImage(doc, dataUrl);
    if (image.naturalWidth <= width) return dataUrl.length <= MAX_THUMBNAIL_CHARS ? dataUrl : null;
    const canvas = doc.createElement('canvas');
    canvas.width = width;
    canvas.height = Math.max(1, Math.round((image.naturalHeight * width) / image.naturalWidth));
    const context = canvas.getContext('2d');
    if (context === null) return dataUrl.length <= MAX_THUMBNAIL_CHARS ? dataUrl : null;
    context.drawImage(image, 0, 0, canvas.width, canvas.height);
    return canvas.toDataURL('image/png');
  } catch {
    return dataUrl.length <= MAX_THUMBNAIL_CHARS ? dataUrl : null;
  }
}
