/** Save a Blob (or a server URL) as a download through a temporary `<a download>`. */

export interface UrlFactory {
  createObjectURL(blob: Blob): string;
  revokeObjectURL(url: string): void;
}

/** Download `blob` as `filename`; the object URL is revoked after the click. */
export function downloadBlob(
  doc: Document,
  blob: Blob,
  filename: string,
  urls: UrlFactory = URL,
): void {
  const url = urls.createObjectURL(blob);
  try {
    downloadUrl(doc, url, filename);
  } finally {
    globalThis.setTimeout(() => urls.revokeObjectURL(url), 0);
  }
}

/** Follow `url` as a download (the server's Content-Disposition names the file). */
export function downloadUrl(doc: Document, url: string, filename: string): void {
  const anchor = doc.createElement('a');
  anchor.href = url;
  anchor.download = filename;
  anchor.hidden = true;
  doc.body.appendChild(anchor);
  anchor.click();
  anchor.remove();
}
