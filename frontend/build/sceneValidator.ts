/**
 * The scene schema's validator, compiled when the frontend is built (and for the dev server and
 * the unit tests), as the module `virtual:scene-validator`. Ajv compiles a schema into a function
 * with `new Function`, which the page's Content-Security-Policy (script-src 'self', no
 * 'unsafe-eval') forbids at run time; its standalone code is that same function as source.
 */
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import Ajv2020Module from 'ajv/dist/2020.js';
import standaloneModule from 'ajv/dist/standalone/index.js';
import type { Plugin } from 'vite';

export const SCENE_VALIDATOR = 'virtual:scene-validator';
const RESOLVED = `\0${SCENE_VALIDATOR}`;
const SCHEMA = fileURLToPath(new URL('../../shared/schema/scene.schema.json', import.meta.url));

// ajv is CommonJS: under Node's ESM interop the exports may sit on .default
const Ajv2020 =
  (Ajv2020Module as unknown as { default?: typeof Ajv2020Module }).default ?? Ajv2020Module;
const standaloneCode =
  (standaloneModule as unknown as { default?: typeof standaloneModule }).default ??
  standaloneModule;

/**
 * The validator as an ES module whose default export is the validate function (the options are
 * those validateScene.ts relies on: every error, not just the first).
 */
export function sceneValidatorSource(schemaPath: string = SCHEMA): string {
  const schema: unknown = JSON.parse(readFileSync(schemaPath, 'utf8'));
  const ajv = new Ajv2020({ allErrors: true, code: { source: true, esm: true } });
  const code = standaloneCode(ajv, ajv.compile(schema as object));
  // the runtime helpers come as require() calls even in ESM output: import them instead
  const imports: string[] = [];
  const body = code.replace(/require\("(ajv\/dist\/runtime\/[\w/]+)"\)\.default/g, (_, path) => {
    const name = `runtime${imports.length}`;
    imports.push(`import ${name} from '${path}';`);
    return name;
  });
  return `${imports.join('\n')}\n${body}`;
}

export function sceneValidator(): Plugin {
  return {
    name: 'jetfield-scene-validator',
    resolveId: (id) => (id === SCENE_VALIDATOR ? RESOLVED : null),
    load(id) {
      if (id !== RESOLVED) return null;
      this.addWatchFile(SCHEMA);
      return sceneValidatorSource();
    },
  };
}
