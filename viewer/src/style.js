// The page's style sheet, injected by the bundle so the page needs no other file.
const CSS = `
html, body { margin: 0; height: 100%; background: #11151c; color: #d8dee9;
  font: 13px/1.4 system-ui, -apple-system, "Segoe UI", sans-serif; overflow: hidden; }
#sl-root { display: grid; grid-template-columns: 1fr 330px; grid-template-rows: 1fr auto auto; height: 100%; }
#sl-views { position: relative; grid-column: 1; grid-row: 1; min-height: 0; }
#sl-views canvas { display: block; width: 100%; height: 100%; }
.sl-view-label { position: absolute; top: 6px; padding: 2px 8px; background: rgba(17,21,28,.75);
  border-radius: 4px; font-weight: 600; pointer-events: none; }
#sl-panel { grid-column: 2; grid-row: 1; overflow-y: auto; padding: 10px 12px;
  border-left: 1px solid #263040; background: #161b24; }
#sl-panel h2 { font-size: 14px; margin: 4px 0 6px; }
#sl-panel h3 { font-size: 13px; margin: 12px 0 4px; color: #aeb8c8; }
#sl-panel table { border-collapse: collapse; width: 100%; }
#sl-panel td, #sl-panel th { padding: 2px 4px; text-align: left; vertical-align: top; }
#sl-panel th { color: #8894a8; font-weight: 500; }
.sl-occluded { color: #ff5a5a; font-weight: 600; }
.sl-clear { color: #3fd6c6; }
.sl-muted { color: #8894a8; }
.sl-swatch { display: inline-block; width: 9px; height: 9px; border-radius: 50%; margin-right: 4px; }
#sl-panes { grid-column: 1 / span 2; grid-row: 2; position: relative; display: flex; gap: 8px;
  justify-content: center; padding: 6px 8px; border-top: 1px solid #263040; background: #11151c; }
.sl-pane-canvas { position: absolute; left: 0; top: 0; width: 100%; height: 100%; pointer-events: none; }
.sl-pane { position: relative; border: 3px solid #263040; box-sizing: content-box; }
.sl-pane-occluded { border-color: #ff1a1a; }
.sl-pane-fov { position: absolute; inset: 0; border-radius: 50%; border: 1px dashed rgba(255,255,255,.55);
  pointer-events: none; }
.sl-pane-label { position: absolute; left: 4px; top: 3px; padding: 0 5px; font-size: 11px;
  background: rgba(17,21,28,.7); border-radius: 3px; }
#sl-controls { grid-column: 1 / span 2; grid-row: 3; display: flex; gap: 10px; align-items: center;
  padding: 6px 10px; border-top: 1px solid #263040; background: #161b24; flex-wrap: wrap; }
#sl-slider { flex: 1; min-width: 200px; }
#sl-controls button, #sl-controls select { background: #263040; color: #d8dee9;
  border: 1px solid #3a465a; border-radius: 4px; padding: 3px 10px; }
#sl-controls label { white-space: nowrap; }
#sl-time { font-variant-numeric: tabular-nums; min-width: 150px; }
`;

export function injectStyle() {
  const style = document.createElement('style');
  style.textContent = CSS;
  document.head.appendChild(style);
}
