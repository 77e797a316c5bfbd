// Friendly names for the generated API types (schema.d.ts is generated: `npm run gen:api`).
import type { components } from "./schema";

type S = components["schemas"];
// FastAPI may split a model into "-Input"/"-Output" schemas; the editor works with the input form.
type Pick2<A extends string, B extends string> = A extends keyof S ? S[A] : B extends keyof S ? S[B] : never;

export type Scheme = Pick2<"Scheme-Input", "Scheme">;
export type Mass = S["Mass"];
export type Device = NonNullable<Scheme["devices"]>[number];
export type Load = NonNullable<Scheme["loads"]>[number];
export type Simulation = S["Simulation"];
export type Signal = NonNullable<S["Clutch"]["engagement"]>;
export type TableSignal = S["TableSignal"];
export type StepSignal = S["StepSignal"];
export type SineSignal = S["SineSignal"];
export type DeviceKind = Device["kind"];
export type LoadKind = Load["kind"];

export type ExampleInfo = S["ExampleInfo"];
export type Diagnostic = S["Diagnostic"];
export type ValidateResponse = S["ValidateResponse"];
export type SRMResponse = S["SRMResponse"];
export type GearsResponse = S["GearsResponse"];
export type SimulateResponse = S["SimulateResponse"];
export type SchemeRecord = S["SchemeRecord"];
export type SchemeInfo = S["SchemeInfo"];
export type RunInfo = S["RunInfo"];
export type RunRecord = S["RunRecord"];
export type ResultEvent = S["Event"];
