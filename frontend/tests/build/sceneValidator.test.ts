import { describe, expect, it } from 'vitest';
import { sceneValidatorSource } from '../../build/sceneValidator';

describe('sceneValidatorSource', () => {
  it('is an ES module that compiles nothing at run time and imports its helpers', () => {
    const source = sceneValidatorSource();
    expect(source).toContain('export default validate');
    expect(source).not.toMatch(/\brequire\(|new Function|\beval\(/);
    expect(source).toMatch(/^import runtime0 from 'ajv\/dist\/runtime\/[\w/]+';$/m);
  });
});
