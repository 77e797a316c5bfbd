// The canvas: nodes and edges derived from the scheme; gestures turned into scheme edits.
import {
  Background, ConnectionMode, Controls, getViewportForBounds, ReactFlow, useReactFlow, useStore, useStoreApi,
  type Edge, type EdgeChange, type Node, type NodeChange, type OnConnect,
} from "@xyflow/react";
import { useCallback, useEffect, useMemo, useRef, type CSSProperties, type DragEvent, type ReactElement } from "react";
import type { Scheme } from "../api/types";
import { newDevice, newLoad, newMass } from "../scheme/catalog";
import { connect, disconnect, moveItems, removeItems, schemeToGraph, type NodeData } from "./graph";
import { nodeTypes } from "./nodes";
import { decodeItem, DND_TYPE, type PaletteItem } from "./Palette";

interface Props {
  scheme: Scheme;
  selected: ReadonlySet<string>;
  errors: ReadonlyMap<string, string[]>;
  onEdit: (s: Scheme, coalesce?: string) => void;
  onSeal: () => void;
  onSelect: (ids: string[]) => void;
  /** changes when another scheme is opened: the view is fitted to it then (and only then) */
  fitKey?: number;
}

/** Add a palette item at a flow position; returns the new scheme and the new item's id. */
export function addItem(scheme: Scheme, p: PaletteItem, x: number, y: number): { scheme: Scheme; id: string } {
  if (p.kind === "mass") { const m = newMass(scheme, x, y); return { scheme: { ...scheme, masses: [...(scheme.masses ?? []), m] }, id: m.id }; }
  if (p.kind === "device") { const d = newDevice(scheme, p.device, x, y); return { scheme: { ...scheme, devices: [...(scheme.devices ?? []), d] }, id: d.id }; }
  const l = newLoad(scheme, p.load, x, y);
  return { scheme: { ...scheme, loads: [...(scheme.loads ?? []), l] }, id: l.id };
}

export function Canvas({ scheme, selected, errors, onEdit, onSeal, onSelect, fitKey = 0 }: Props): ReactElement {
  const flow = useReactFlow();
  // fit the view to an opened scheme once its nodes are measured; never when items are added, so
  // the first item dropped on an empty scheme stays where it was dropped
  const fitted = useRef(-1);
  const box = useRef<HTMLDivElement>(null);
  const store = useStoreApi();
  useEffect(() => {
    if (fitted.current === fitKey) return;
    fitted.current = fitKey;
    let frame = 0, tries = 0;
    const attempt = () => {
      const nodes = flow.getNodes();
      const { width, height } = store.getState();
      const el = box.current;
      // nodes measured, and the flow's size caught up with its box (after a layout change)
      const measured = nodes.every((n) => flow.getInternalNode(n.id)?.measured?.width)
        && (!el || (Math.abs(el.clientWidth - width) <= 2 && Math.abs(el.clientHeight - height) <= 2));
      if (!nodes.length) return;
      if ((!measured || !width || !height) && tries++ < 120) { frame = requestAnimationFrame(attempt); return; }
      // computed here and set directly: fitView() of a controlled flow waits for a nodes change
      const bounds = flow.getNodesBounds(nodes);
      if (width && height && bounds.width) void flow.setViewport(getViewportForBounds(bounds, width, height, 0.2, 1.2, 0.12));
    };
    frame = requestAnimationFrame(attempt);
    return () => cancelAnimationFrame(frame);
  }, [fitKey, flow, store]);
  const graph = useMemo(() => schemeToGraph(scheme), [scheme]);
  const nodes: Node<NodeData>[] = useMemo(() => graph.nodes.map((n) => {
    const errs = errors.get(n.id);
    return { ...n, selected: selected.has(n.id), data: errs ? { ...n.data, errors: errs } : n.data };
  }), [graph, selected, errors]);
  const edges: Edge[] = useMemo(() => graph.edges.map((e) => ({
    ...e, type: "straight", selected: selected.has(e.id), className: errors.has(e.source) ? "edge-error" : "",
  })), [graph, selected, errors]);

  const onNodesChange = useCallback((changes: NodeChange<Node<NodeData>>[]) => {
    const moves = new Map<string, { x: number; y: number }>();
    let dragging = false, dropped = false;
    const sel = new Set(selected);
    let selChanged = false;
    for (const c of changes) {
      if (c.type === "position" && c.position) { moves.set(c.id, c.position); if (c.dragging) dragging = true; else dropped = true; }
      if (c.type === "position" && c.dragging === false) dropped = true;
      if (c.type === "select") { selChanged = true; if (c.selected) sel.add(c.id); else sel.delete(c.id); }
    }
    if (moves.size) onEdit(moveItems(scheme, moves), "drag");
    if (dropped && !dragging) onSeal();
    if (selChanged) onSelect([...sel]);
  }, [scheme, selected, onEdit, onSeal, onSelect]);

  const onEdgesChange = useCallback((changes: EdgeChange[]) => {
    const sel = new Set(selected);
    let selChanged = false;
    for (const c of changes) if (c.type === "select") { selChanged = true; if (c.selected) sel.add(c.id); else sel.delete(c.id); }
    if (selChanged) onSelect([...sel]);
  }, [selected, onSelect]);

  const onConnect: OnConnect = useCallback((c) => {
    const next = connect(scheme, c);
    if (next) onEdit(next);
  }, [scheme, onEdit]);

  const onDelete = useCallback(({ nodes: ns, edges: es }: { nodes: Node[]; edges: Edge[] }) => {
    let next = removeItems(scheme, ns.map((n) => n.id));
    for (const e of es) if (!ns.some((n) => n.id === e.source)) next = disconnect(next, e.id);
    onEdit(next);
    onSelect([]);
  }, [scheme, onEdit, onSelect]);

  const onDrop = useCallback((ev: DragEvent) => {
    ev.preventDefault();
    const item = decodeItem(ev.dataTransfer.getData(DND_TYPE) || ev.dataTransfer.getData("text/plain"));
    if (!item) return;
    const p = flow.screenToFlowPosition({ x: ev.clientX, y: ev.clientY });
    const { scheme: next, id } = addItem(scheme, item, Math.round((p.x - 20) / 10) * 10, Math.round((p.y - 30) / 10) * 10);
    onEdit(next);
    onSelect([id]);
  }, [flow, scheme, onEdit, onSelect]);

  // keep labels at ≥ ~10 px on screen when zoomed out (MZKT-size schemes)
  const zoom = useStore((st) => st.transform[2]);
  const labelScale = Math.min(1.6, Math.max(1, 0.8 / zoom));
  // with one or two items in error their messages stay open; with more, on hover or selection
  const fewErrors = errors.size > 0 && errors.size <= 2;
  return (
    <div ref={box} className={`canvas${fewErrors ? " few-errors" : ""}`} data-testid="canvas" style={{ "--label-scale": labelScale } as CSSProperties} onDragOver={(e) => { e.preventDefault(); e.dataTransfer.dropEffect = "copy"; }} onDrop={onDrop}>
      <ReactFlow
        nodes={nodes} edges={edges} nodeTypes={nodeTypes}
        onNodesChange={onNodesChange} onEdgesChange={onEdgesChange} onConnect={onConnect} onDelete={onDelete}
        onPaneClick={() => onSelect([])}
        connectionMode={ConnectionMode.Loose} connectionRadius={30}
        deleteKeyCode={["Delete", "Backspace"]} multiSelectionKeyCode={["Shift", "Meta", "Control"]}
        minZoom={0.2} maxZoom={3} snapToGrid snapGrid={[10, 10]}
        proOptions={{ hideAttribution: true }}
      >
        <Background gap={20} />
        <Controls showInteractive={false} />
      </ReactFlow>
    </div>
  );
}
