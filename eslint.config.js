// ESLint for the TypeScript of the frontend, its build and unit tests, the browser tests and the
// root configs.
// `npm test` runs `eslint --max-warnings 0 .`; the Python has ruff.
import js from '@eslint/js';
import stylistic from '@stylistic/eslint-plugin';
import { defineConfig } from 'eslint/config';
import globals from 'globals';
import tseslint from 'typescript-eslint';

/** What the editor's model must not reach: it stays plain data and math (no DOM, no three.js). */
const OUTSIDE_MODEL = [
  'view',
  'interaction',
  'panels',
  'dialogs',
  'api',
  'app',
  'testHook',
  'main',
];

export default defineConfig(
  {
    ignores: [
      '**/dist/**',
      '**/node_modules/**',
      'test-results/**',
      '.venv/**',
      'frontend/src/model/generated/**',
    ],
  },
  {
    files: [
      'frontend/src/**/*.ts',
      'frontend/tests/**/*.ts',
      'frontend/build/**/*.ts',
      'e2e/**/*.ts',
      '*.config.ts',
      '*.config.js',
    ],
    extends: [js.configs.recommended, tseslint.configs.recommended],
    plugins: { '@stylistic': stylistic },
    languageOptions: { globals: { ...globals.browser, ...globals.node } },
    rules: {
      '@stylistic/max-len': ['error', { code: 100, tabWidth: 2, ignoreUrls: true }],
      // `_name` marks a parameter a signature needs and the body does not read; a rest sibling
      // (`const { id, ...rest }`) is how a key is left out of a copy
      '@typescript-eslint/no-unused-vars': [
        'error',
        { argsIgnorePattern: '^_', ignoreRestSiblings: true },
      ],
    },
  },
  {
    files: ['frontend/src/model/**/*.ts'],
    rules: {
      'no-restricted-imports': [
        'error',
        {
          patterns: [
            {
              group: ['three', 'three/*'],
              message: 'model/ is plain data and math: draw in view/.',
            },
            {
              group: OUTSIDE_MODEL.flatMap((dir) => [
                `../${dir}`,
                `../${dir}/*`,
                `../../${dir}`,
                `../../${dir}/*`,
              ]),
              message: 'model/ depends on nothing else in frontend/src (see its tsconfig.json).',
            },
          ],
        },
      ],
    },
  },
  {
    files: ['frontend/src/interaction/**/*.ts'],
    rules: {
      'no-restricted-imports': [
        'error',
        {
          patterns: [
            {
              group: ['../view/*'],
              message: 'view/ depends on interaction/, not the other way (interaction/pointer.ts).',
            },
          ],
        },
      ],
    },
  },
);
