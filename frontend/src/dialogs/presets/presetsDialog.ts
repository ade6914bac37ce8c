/**
 * The preset library: search by name and tag, sort by date or name, in two lists: "Mine" (the
 * presets whose edit tokens this browser holds, published or not) and the team library (presets
 * their owners published). Per preset: open (latest or any version), its versions, duplicate
 * into a preset of this browser; for its own presets also rename, publish or unpublish, delete.
 * Every name and description is text.
 */
import type { CurrentPreset } from '../currentPreset';
import { append, button, h, labelled, replaceChildren } from '../../view/dom';
import { closeDialog, dialogShell, openDialog } from '../shell';
import type { MessageLine } from '../messageLine';
import type {
  PresetPage,
  PresetSearch,
  PresetsClient,
  PresetSummary,
} from '../../api/presetsClient';
import type { SceneLoader } from '../sceneLoader';

type Client = Pick<
  PresetsClient,
  | 'list'
  | 'owned'
  | 'canEdit'
  | 'get'
  | 'update'
  | 'setPublished'
  | 'remove'
  | 'duplicate'
  | 'versions'
>;

/** "3 presets", "Showing 100 of 140 presets", or `none` when the page is empty. */
function countText(page: PresetPage, shown: number, none: string, where: string): string {
  if (page.total === 0) return none;
  if (page.total > shown) return `Showing ${shown} of ${page.total} presets ${where}`;
  return `${page.total} preset${page.total === 1 ? '' : 's'} ${where}`;
}

/** A short date and time for lists ("2026-12-14 05:42"), from an ISO string. */
export function shortDate(iso: string): string {
  const date = new Date(iso);
  if (Number.isNaN(date.getTime())) return iso;
  const pad = (n: number) => String(n).padStart(2, '0');
  return (
    `${date.getFullYear()}-${pad(date.getMonth() + 1)}-${pad(date.getDate())} ` +
    `${pad(date.getHours())}:${pad(date.getMinutes())}`
  );
}

export const SORTS: Record<string, Pick<PresetSearch, 'sort' | 'order'> & { label: string }> = {
  'updated-desc': { sort: 'updated', order: 'desc', label: 'Last changed, newest first' },
  'updated-asc': { sort: 'updated', order: 'asc', label: 'Last changed, oldest first' },
  'created-desc': { sort: 'created', order: 'desc', label: 'Created, newest first' },
  'created-asc': { sort: 'created', order: 'asc', label: 'Created, oldest first' },
  'name-asc': { sort: 'name', order: 'asc', label: 'Name, A to Z' },
};

const PAGE_SIZE = 100;

export class PresetsDialog {
  readonly dialog: HTMLDialogElement;
  private readonly query: HTMLInputElement;
  private readonly tag: HTMLInputElement;
  private readonly sort: HTMLSelectElement;
  private readonly mine: HTMLUListElement;
  private readonly mineTotal: HTMLElement;
  private readonly list: HTMLUListElement;
  private readonly total: HTMLElement;
  private revision = 0;

  constructor(
    private readonly doc: Document,
    private readonly client: Client,
    private readonly loader: SceneLoader,
    private readonly current: CurrentPreset,
    private readonly messages: MessageLine,
  ) {
    const { dialog, body } = dialogShell(doc, 'Presets', 'presets-dialog');
    this.dialog = dialog;
    this.query = h(doc, 'input', {
      type: 'search',
      name: 'q',
      placeholder: 'Name contains…',
      autocomplete: 'off',
    });
    this.tag = h(doc, 'input', {
      type: 'search',
      name: 'tag',
      placeholder: 'tag',
      autocomplete: 'off',
    });
    this.sort = h(
      doc,
      'select',
      { name: 'sort' },
      ...Object.entries(SORTS).map(([value, s]) => h(doc, 'option', { value }, s.label)),
    );
    for (const input of [this.query, this.tag])
      input.addEventListener('input', () => void this.refresh());
    this.sort.addEventListener('change', () => void this.refresh());
    this.mine = h(doc, 'ul', {
      class: 'jf-presets',
      'aria-label': 'My presets',
      'data-testid': 'presets-mine',
    });
    this.mineTotal = h(doc, 'p', { class: 'jf-hint', 'data-testid': 'presets-mine-total' });
    this.list = h(doc, 'ul', {
      class: 'jf-presets',
      'aria-label': 'Team library',
      'data-testid': 'presets-team',
    });
    this.total = h(doc, 'p', { class: 'jf-hint', 'data-testid': 'presets-total' });
    append(
      body,
      h(
        doc,
        'div',
        { class: 'jf-filters' },
        labelled(doc, 'Search', this.query),
        labelled(doc, 'Tag', this.tag),
        labelled(doc, 'Sort', this.sort),
      ),
      h(doc, 'h3', {}, 'Mine'),
      this.mineTotal,
      this.mine,
      h(doc, 'h3', {}, 'Team library'),
      this.total,
      this.list,
    );
  }

  async open(): Promise<void> {
    openDialog(this.dialog);
    await this.refresh();
  }

  /** Reload both lists for the current filters; answers of superseded searches are dropped. */
  async refresh(): Promise<void> {
    const revision = ++this.revision;
    const sort = SORTS[this.sort.value] ?? SORTS['updated-desc'];
    const search: PresetSearch = {
      q: this.query.value.trim() || undefined,
      tag: this.tag.value.trim() || undefined,
      sort: sort.sort,
      order: sort.order,
      limit: PAGE_SIZE,
    };
    try {
      const [mine, team] = await Promise.all([
        this.client.owned(search),
        this.client.list(search),
      ]);
      if (revision !== this.revision) return;
      replaceChildren(this.mine, ...mine.items.map((item) => this.row(item, true)));
      this.mineTotal.textContent = countText(
        mine,
        mine.items.length,
        'None of yours here: presets saved or duplicated in this browser, or opened from an ' +
          'edit link, are listed here.',
        'you can edit',
      );
      // the browser's own published presets are listed once, under Mine
      const others = team.items.filter((item) => !this.client.canEdit(item.id));
      replaceChildren(this.list, ...others.map((item) => this.row(item, false)));
      this.total.textContent = countText(
        team,
        team.items.length,
        'No presets match in the team library.',
        'in the team library',
      );
    } catch (error) {
      if (revision === this.revision) this.messages.error('Cannot list presets', error);
    }
  }

  /** One preset; `editable`: this browser holds its token (rename, publish, delete). */
  private row(item: PresetSummary, editable: boolean): HTMLLIElement {
    const doc = this.doc;
    const versions = h(doc, 'ol', {
      class: 'jf-versions',
      'aria-label': `Versions of ${item.name}`,
      hidden: true,
    });
    const editor = h(doc, 'div', { class: 'jf-rename', hidden: true });
    const deleteButton = button(doc, 'Delete', () => void this.remove(item, deleteButton));
    const li = h(
      doc,
      'li',
      { class: 'jf-preset', 'data-testid': 'preset-row', 'data-id': item.id },
      item.thumbnailUrl
        ? h(doc, 'img', { src: item.thumbnailUrl, alt: '', width: 96, height: 72 })
        : h(doc, 'div', { class: 'jf-no-thumb' }),
      h(
        doc,
        'div',
        { class: 'jf-preset-text' },
        h(doc, 'strong', { class: 'jf-name', 'data-testid': 'preset-name' }, item.name),
        item.description ? h(doc, 'span', { class: 'jf-description' }, item.description) : null,
        h(
          doc,
          'span',
          { class: 'jf-meta' },
          [
            `version ${item.currentVersion}`,
            `changed ${shortDate(item.updatedAt)}`,
            item.author ? `by ${item.author}` : '',
            item.tags.length > 0 ? `tags: ${item.tags.join(', ')}` : '',
            editable ? (item.published ? 'in the team library' : 'only you') : '',
          ]
            .filter(Boolean)
            .join(' · '),
        ),
      ),
      h(
        doc,
        'div',
        { class: 'jf-actions' },
        button(doc, 'Open', () => void this.openVersion(item, null)),
        button(doc, 'Versions', () => void this.toggleVersions(item, versions)),
        editable ? button(doc, 'Rename', () => this.showRename(item, editor)) : null,
        button(doc, 'Duplicate', () => void this.duplicate(item)),
        editable
          ? button(doc, item.published ? 'Unpublish' : 'Publish', () => void this.publish(item))
          : null,
        editable ? deleteButton : null,
      ),
      editor,
      versions,
    );
    return li;
  }

  private async openVersion(item: PresetSummary, version: number | null): Promise<void> {
    try {
      const preset = await this.client.get(item.id, version);
      if (this.loader.openPreset(preset, false)) closeDialog(this.dialog);
    } catch (error) {
      this.messages.error(`Cannot open "${item.name}"`, error);
    }
  }

  private async toggleVersions(item: PresetSummary, list: HTMLOListElement): Promise<void> {
    if (!list.hidden) {
      list.hidden = true;
      return;
    }
    try {
      const versions = await this.client.versions(item.id);
      const doc = this.doc;
      replaceChildren(
        list,
        ...versions.map((v) =>
          h(
            doc,
            'li',
            { 'data-testid': 'preset-version', 'data-version': v.version },
            h(doc, 'span', {}, `Version ${v.version} · ${shortDate(v.createdAt)}`),
            button(doc, `Open version ${v.version}`, () => void this.openVersion(item, v.version)),
          ),
        ),
      );
      list.hidden = false;
    } catch (error) {
      this.messages.error(`Cannot list the versions of "${item.name}"`, error);
    }
  }

  private showRename(item: PresetSummary, editor: HTMLElement): void {
    const doc = this.doc;
    const input = h(doc, 'input', {
      type: 'text',
      name: 'rename',
      maxlength: 120,
      'aria-label': `New name for ${item.name}`,
    });
    input.value = item.name;
    const save = async () => {
      const name = input.value.trim();
      if (name === '') {
        this.messages.show('A preset needs a name', 'error');
        return;
      }
      try {
        const updated = await this.client.update(item.id, { name });
        this.current.renamed(updated);
        this.messages.show(`Renamed to "${updated.name}"`);
        await this.refresh();
      } catch (error) {
        this.messages.error('Rename failed', error);
      }
    };
    input.addEventListener('keydown', (event) => {
      if (event.key === 'Enter') void save();
    });
    replaceChildren(
      editor,
      input,
      button(doc, 'Save name', () => void save()),
      button(doc, 'Cancel', () => (editor.hidden = true)),
    );
    editor.hidden = false;
    input.focus();
  }

  private async duplicate(item: PresetSummary): Promise<void> {
    try {
      const copy = await this.client.duplicate(item.id);
      this.messages.show(`Duplicated as "${copy.name}"`);
      await this.refresh();
    } catch (error) {
      this.messages.error('Duplicate failed', error);
    }
  }

  private async publish(item: PresetSummary): Promise<void> {
    try {
      const updated = await this.client.setPublished(item.id, !item.published);
      this.messages.show(
        updated.published
          ? `Published "${updated.name}" to the team library`
          : `Took "${updated.name}" out of the team library (its links still open it)`,
      );
      await this.refresh();
    } catch (error) {
      this.messages.error('Publishing failed', error);
    }
  }

  /** The first click arms the button ("Really delete?"), the second deletes. */
  private async remove(item: PresetSummary, control: HTMLButtonElement): Promise<void> {
    if (control.dataset.armed !== 'true') {
      control.dataset.armed = 'true';
      control.textContent = 'Really delete?';
      return;
    }
    try {
      await this.client.remove(item.id);
      this.current.deleted(item.id);
      this.messages.show(`Deleted "${item.name}"`);
      await this.refresh();
    } catch (error) {
      this.messages.error('Delete failed', error);
    }
  }
}
