/**
 * A background job's progress bar, progress line and Cancel button, following one job at a time
 * until it ends: the part the Export and Project dialogs share.
 */
import { button, h } from '../../view/dom';
import type { Job } from '../../api/exportsClient';
import { progressText, type Sleep, watchJob } from './jobWatcher';

/** What the view needs of a jobs client. */
export interface JobsApi {
  job(id: string): Promise<Job>;
  cancel(id: string): Promise<unknown>;
}

export interface JobProgressOptions {
  /**
   * Names the job in the bar's label and the button: "Export" gives "Export progress", "Cancel
   * export".
   */
  readonly noun: string;
  /** data-testid of the box; its text line gets `${testId}-text`. */
  readonly testId: string;
  /** Told when the cancel request itself fails (the job may still be running). */
  readonly onCancelError: (error: unknown) => void;
  readonly sleep?: Sleep;
}

export class JobProgressView {
  readonly element: HTMLElement;
  private readonly bar: HTMLProgressElement;
  private readonly line: HTMLElement;
  private readonly cancelButton: HTMLButtonElement;
  private running: { job: Job; stop: AbortController } | null = null;

  constructor(
    doc: Document,
    private readonly client: JobsApi,
    private readonly options: JobProgressOptions,
  ) {
    this.bar = h(doc, 'progress', { max: 1, value: 0, 'aria-label': `${options.noun} progress` });
    this.line = h(doc, 'span', { 'data-testid': `${options.testId}-text` });
    this.cancelButton = button(
      doc,
      `Cancel ${options.noun.toLowerCase()}`,
      () => void this.cancel(),
    );
    this.element = h(
      doc,
      'div',
      { class: 'jf-progress', 'data-testid': options.testId, hidden: true },
      this.bar,
      this.line,
      this.cancelButton,
    );
  }

  /** True while a job is being followed. */
  get busy(): boolean {
    return this.running !== null;
  }

  /**
   * Show the bar and follow `first` until it is final (or `dispose`); returns the last snapshot.
   */
  async follow(first: Job): Promise<Job> {
    const stop = new AbortController();
    this.running = { job: first, stop };
    this.element.hidden = false;
    this.cancelButton.disabled = false;
    try {
      return await watchJob(this.client, first, {
        signal: stop.signal,
        sleep: this.options.sleep,
        onUpdate: (job) => {
          if (this.running) this.running = { job, stop };
          this.bar.value = Math.max(0, Math.min(1, job.progress));
          this.line.textContent = progressText(job);
          this.element.dataset.status = job.status;
        },
      });
    } finally {
      this.cancelButton.disabled = true;
      this.running = null;
    }
  }

  hide(): void {
    this.element.hidden = true;
  }

  private async cancel(): Promise<void> {
    const running = this.running;
    if (running === null) return;
    this.cancelButton.disabled = true;
    try {
      await this.client.cancel(running.job.id);
    } catch (error) {
      this.cancelButton.disabled = false;
      this.options.onCancelError(error);
    }
  }

  /** Stop following the job (the dialog is being removed); the job itself keeps running. */
  dispose(): void {
    this.running?.stop.abort();
  }
}
