// Units, help texts, bounds and defaults of the scheme's parameters, read from the JSON Schema that
// the backend's pydantic model exports (the OpenAPI components of the service): `x-unit` is the unit,
// `description` the help, `minimum` / `exclusiveMinimum` / `maximum` / `exclusiveMaximum` the bounds
// (whichever the model declares), `default` the default and `required` whether a value is needed.
// Nothing here is typed in by hand: a bound added to the model shows up in the editor.

export interface SchemaNode {
  type?: string | string[];
  anyOf?: SchemaNode[];
  oneOf?: SchemaNode[];
  allOf?: SchemaNode[];
  items?: SchemaNode;
  $ref?: string;
  const?: unknown;
  minimum?: number;
  exclusiveMinimum?: number;
  maximum?: number;
  exclusiveMaximum?: number;
  description?: string;
  default?: unknown;
  "x-unit"?: string;
  properties?: Record<string, SchemaNode>;
  required?: string[];
  [k: string]: unknown;
}

export interface FieldFacts {
  unit?: string;
  help?: string;
  /** inclusive bounds */
  min?: number;
  max?: number;
  /** exclusive bounds */
  gt?: number;
  lt?: number;
  default?: number;
  required: boolean;
}

const num = (v: unknown): number | undefined => (typeof v === "number" && Number.isFinite(v) ? v : undefined);

/** The nodes whose bounds apply to a number of this property: itself, its numeric anyOf/oneOf/allOf
 * branches, and for a list of numbers its items. */
function numericNodes(p: SchemaNode): SchemaNode[] {
  const out: SchemaNode[] = [p];
  for (const alt of [...(p.anyOf ?? []), ...(p.oneOf ?? []), ...(p.allOf ?? [])]) {
    const t = alt.type;
    if (t === "number" || t === "integer" || (Array.isArray(t) && (t.includes("number") || t.includes("integer")))) out.push(alt);
    if (alt.items) out.push(alt.items);
  }
  if (p.items) out.push(p.items);
  return out;
}

/** Facts of one property of a model. */
export function propertyFacts(p: SchemaNode, required: boolean): FieldFacts {
  const nodes = numericNodes(p);
  const pick = (k: "minimum" | "exclusiveMinimum" | "maximum" | "exclusiveMaximum") => nodes.map((n) => num(n[k])).find((v) => v !== undefined);
  const f: FieldFacts = { required };
  const unit = typeof p["x-unit"] === "string" ? p["x-unit"] : undefined;
  if (unit) f.unit = unit;
  if (typeof p.description === "string") f.help = p.description;
  const min = pick("minimum"), gt = pick("exclusiveMinimum"), max = pick("maximum"), lt = pick("exclusiveMaximum");
  if (min !== undefined) f.min = min;
  if (gt !== undefined) f.gt = gt;
  if (max !== undefined) f.max = max;
  if (lt !== undefined) f.lt = lt;
  const d = num(p.default);
  if (d !== undefined) f.default = d;
  return f;
}

/** Facts of every property of a model, by property name. */
export function modelFacts(model: SchemaNode | undefined): Map<string, FieldFacts> {
  const out = new Map<string, FieldFacts>();
  if (!model?.properties) return out;
  const req = new Set(model.required ?? []);
  for (const [k, p] of Object.entries(model.properties)) out.set(k, propertyFacts(p, req.has(k)));
  return out;
}

/** The model of a device or load kind: the schema whose `kind` property is that constant. */
export function modelOfKind(schemas: Record<string, SchemaNode>, kind: string): SchemaNode | undefined {
  return Object.values(schemas).find((s) => s.properties?.kind?.const === kind);
}

/** The numeric bounds of a field as one line, e.g. "> 0", "≥ 0 and ≤ 1" ("" when unbounded). */
export function describeBounds(f: Pick<FieldFacts, "min" | "max" | "gt" | "lt">): string {
  const parts: string[] = [];
  if (f.gt !== undefined) parts.push(`> ${f.gt}`);
  else if (f.min !== undefined) parts.push(`≥ ${f.min}`);
  if (f.lt !== undefined) parts.push(`< ${f.lt}`);
  else if (f.max !== undefined) parts.push(`≤ ${f.max}`);
  return parts.join(" and ");
}
