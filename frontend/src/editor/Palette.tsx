// Palette of masses, every device kind and the loads; drag an entry onto the canvas, double-click it,
// or focus it with Tab and press Enter (the keyboard way to add an item).
import type { ReactElement } from "react";
import type { DeviceKind, LoadKind } from "../api/types";
import { DEVICE_KINDS, LOAD_KINDS } from "../scheme/catalog";
import { DeviceSymbol, LoadSymbol, MassSymbol } from "./symbols";

export const DND_TYPE = "application/x-vsdyn-item";
export type PaletteItem = { kind: "mass" } | { kind: "device"; device: DeviceKind } | { kind: "load"; load: LoadKind };

export const encodeItem = (p: PaletteItem): string => (p.kind === "mass" ? "mass" : p.kind === "device" ? `device:${p.device}` : `load:${p.load}`);
export function decodeItem(s: string): PaletteItem | null {
  if (s === "mass") return { kind: "mass" };
  const [a, b] = s.split(":");
  if (a === "device" && b && b in DEVICE_KINDS) return { kind: "device", device: b as DeviceKind };
  if (a === "load" && b && b in LOAD_KINDS) return { kind: "load", load: b as LoadKind };
  return null;
}

function Entry({ item, title, children, onAdd }: { item: PaletteItem; title: string; children: ReactElement; onAdd: (p: PaletteItem) => void }): ReactElement {
  const code = encodeItem(item);
  return (
    <div className="palette-item" draggable data-testid={`palette-${code}`} title={`${title}: drag onto the canvas, double-click, or Enter`}
      role="button" tabIndex={0}
      onKeyDown={(e) => { if (e.key === "Enter" || e.key === " ") { e.preventDefault(); onAdd(item); } }}
      onDragStart={(e) => { e.dataTransfer.setData(DND_TYPE, code); e.dataTransfer.setData("text/plain", code); e.dataTransfer.effectAllowed = "copy"; }}
      onDoubleClick={() => onAdd(item)}>
      <span className="palette-icon">{children}</span>
      <span>{title}</span>
    </div>
  );
}

export function Palette({ onAdd }: { onAdd: (p: PaletteItem) => void }): ReactElement {
  return (
    <aside className="palette" aria-label="Palette">
      <h2>Masses</h2>
      <Entry item={{ kind: "mass" }} title="Mass" onAdd={onAdd}><MassSymbol height={26} width={10} /></Entry>
      <h2>Devices</h2>
      {(Object.keys(DEVICE_KINDS) as DeviceKind[]).map((k) => (
        <Entry key={k} item={{ kind: "device", device: k }} title={DEVICE_KINDS[k].title} onAdd={onAdd}><DeviceSymbol kind={k} size={36} /></Entry>
      ))}
      <h2>Loads</h2>
      {(Object.keys(LOAD_KINDS) as LoadKind[]).map((k) => (
        <Entry key={k} item={{ kind: "load", load: k }} title={LOAD_KINDS[k].title} onAdd={onAdd}><LoadSymbol kind={k} size={36} /></Entry>
      ))}
    </aside>
  );
}
