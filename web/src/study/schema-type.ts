/**
 * The TypeScript type a JSON Schema object describes, computed from the schema itself (jsPsych
 * plugins do the same with their `info`), so a parameter type cannot drift from the schema the
 * protocol is validated against. Declare the schema `as const` and write
 * `type Params = SchemaType<typeof PARAMS_SCHEMA>`.
 *
 * Covers the keywords the parameter schemas use: `type` (object, array, number, integer,
 * string, boolean), `enum`, `properties`, `required`, `items`. A property with a `default` is
 * required in the type: Ajv's `useDefaults` (protocol.ts) fills it in before anything reads it.
 */
export type SchemaType<S> = S extends { readonly enum: readonly (infer E)[] }
  ? E
  : S extends { readonly type: 'number' | 'integer' }
    ? number
    : S extends { readonly type: 'string' }
      ? string
      : S extends { readonly type: 'boolean' }
        ? boolean
        : S extends { readonly type: 'array'; readonly items: infer I }
          ? SchemaType<I>[]
          : S extends { readonly type: 'object'; readonly properties: infer P }
            ? ObjectType<P, RequiredKeys<S> | DefaultedKeys<P>>
            : unknown;

type RequiredKeys<S> = S extends { readonly required: readonly (infer K)[] } ? K : never;

type DefaultedKeys<P> = { [K in keyof P]: P[K] extends { readonly default: unknown } ? K : never }[keyof P];

/** Flattened into one object literal type, so editors show `{ scale: …; greyMs: number }`. */
type ObjectType<P, Present> = {
  -readonly [K in keyof P as K extends Present ? K : never]: SchemaType<P[K]>;
} & {
  -readonly [K in keyof P as K extends Present ? never : K]?: SchemaType<P[K]>;
} extends infer O
  ? { [K in keyof O]: O[K] }
  : never;
