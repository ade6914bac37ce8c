/** Types of scripts/gen-types.mjs, for the vitest check that imports it. */
export declare const SCHEMA_PATH: string;
export declare const OUTPUT_PATH: string;
export declare function generateSceneTypes(): Promise<string>;
