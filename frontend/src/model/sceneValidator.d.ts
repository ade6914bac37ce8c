/** The scene schema's validator, compiled at build time (frontend/build/sceneValidator.ts). */
declare module 'virtual:scene-validator' {
  import type { ValidateFunction } from 'ajv/dist/2020';

  const validate: ValidateFunction;
  export default validate;
}
