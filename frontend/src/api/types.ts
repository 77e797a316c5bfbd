// Friendly names for the generated API types. schema.d.ts is GENERATED (`npm run gen:api`);
// every type here is read off an operation of it, so a renamed model on the server cannot drift.
import type { components, paths } from "./schema";

type Json<C> = C extends { content: { "application/json": infer R } } ? R : never;
type Ok<Op> = Op extends { responses: { 200: infer R } } ? Json<R> : Op extends { responses: { 201: infer R } } ? Json<R> : never;
type Body<Op> = Op extends { requestBody?: infer B } ? Json<NonNullable<B>> : never;

export type Scheme = Body<paths["/api/validate"]["post"]>;
export type Mass = NonNullable<Scheme["masses"]>[number];
export type Device = NonNullable<Scheme["devices"]>[number];
export type Load = NonNullable<Scheme["loads"]>[number];
export type Simulation = Scheme["simulation"];
export type Signal = NonNullable<Extract<Device, { kind: "clutch" }>["engagement"]>;
export type DeviceKind = Device["kind"];
export type Trigger = components["schemas"]["Trigger"];
export type LoadKind = Load["kind"];

export type ExampleInfo = Ok<paths["/api/examples"]["get"]>[number];
export type ValidateResponse = Ok<paths["/api/validate"]["post"]>;
export type Diagnostic = ValidateResponse["diagnostics"][number];
export type SRMResponse = Ok<paths["/api/srm"]["post"]>;
export type GearsResponse = Ok<paths["/api/gears"]["post"]>;
export type SimulateResponse = Ok<paths["/api/simulate"]["post"]>;
export type SchemeRecord = Ok<paths["/api/schemes/{scheme_id}"]["get"]>;
export type SchemeInfo = Ok<paths["/api/schemes"]["get"]>[number];
export type RunInfo = Ok<paths["/api/schemes/{scheme_id}/runs"]["get"]>[number];
export type RunRecord = Ok<paths["/api/runs/{run_id}"]["get"]>;
export type ResultEvent = SimulateResponse["events"][number];
export type ErrorBody = components["schemas"]["ErrorBody"];
export type StudyCreated = Ok<paths["/api/studies"]["post"]>;
export type StudyInfo = Ok<paths["/api/studies/{study_id}"]["get"]>;
export type StudyResults = Ok<paths["/api/studies/{study_id}/results"]["get"]>;
export type StudyRun = Ok<paths["/api/studies/{study_id}/runs/{index}"]["get"]>;
