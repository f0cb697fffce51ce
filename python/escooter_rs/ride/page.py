"""One self-contained HTML page of a ride or of a city's rides: it works offline.

No map tiles, no scripts or styles from elsewhere: the data are embedded as JSON and drawn
as inline SVG by a short script in the page. Three views: the track (segments, or road
cells) on an equirectangular projection about the data's mean latitude, coloured by seed
001's comfort colour; a_w against speed (with the speed fit, for a city); and a_w along the
ride (by distance) or, for a city, the number of passes per cell.
"""

from __future__ import annotations

import html
import json
from pathlib import Path
from typing import Any

from .outputs import COLOUR_HEX, finite

__all__ = ["write_page"]

_STYLE = """
body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;margin:0 auto;max-width:1200px;padding:16px 24px;
 color:#222;background:#fff}
h1{font-size:1.5em;margin:.2em 0}h2{font-size:1.15em;margin:1.2em 0 .4em}
.grid{display:grid;grid-template-columns:repeat(auto-fit,minmax(520px,1fr));gap:16px}
.card{border:1px solid #ddd;border-radius:6px;padding:8px}svg{width:100%;height:auto;display:block}
table{border-collapse:collapse;font-size:.9em}td,th{padding:2px 8px;border-bottom:1px solid #eee;text-align:left}
.legend span{display:inline-block;width:14px;height:14px;margin:0 4px 0 12px;vertical-align:middle;border-radius:2px}
.notes{font-size:.85em;color:#444}.scroll{overflow-x:auto}
"""

_SCRIPT = r"""
const D = JSON.parse(document.getElementById('data').textContent);
const NS = 'http://www.w3.org/2000/svg';
function el(tag, attrs, parent, text){const e=document.createElementNS(NS,tag);
 for(const k in attrs)e.setAttribute(k,attrs[k]);if(text!==undefined){const t=document.createElementNS(NS,'title');
 t.textContent=text;e.appendChild(t);}if(parent)parent.appendChild(e);return e;}
function svg(id,w,h){const s=el('svg',{viewBox:`0 0 ${w} ${h}`,role:'img'});document.getElementById(id).appendChild(s);
 return s;}
function nice(lo,hi,n){const span=hi-lo||1,step0=span/n,mag=Math.pow(10,Math.floor(Math.log10(step0)));
 const step=[1,2,5,10].map(m=>m*mag).find(s=>span/s<=n)||mag*10;const out=[];for(let v=Math.ceil(lo/step)*step;
 v<=hi+1e-9;v+=step)out.push(+v.toPrecision(6));return out;}
function axes(s,x0,x1,y0,y1,box,xl,yl){const [L,T,W,H]=box;const X=v=>L+(v-x0)/(x1-x0||1)*W,
  Y=v=>T+H-(v-y0)/(y1-y0||1)*H;
 el('rect',{x:L,y:T,width:W,height:H,fill:'none',stroke:'#999'},s);
 for(const v of nice(x0,x1,8)){el('line',{x1:X(v),x2:X(v),y1:T+H,y2:T+H+5,stroke:'#666'},s);
  const t=el('text',{x:X(v),y:T+H+18,'text-anchor':'middle','font-size':12},s);t.textContent=v;}
 for(const v of nice(y0,y1,6)){el('line',{x1:L-5,x2:L,y1:Y(v),y2:Y(v),stroke:'#666'},s);
  el('line',{x1:L,x2:L+W,y1:Y(v),y2:Y(v),stroke:'#eee'},s);const t=el('text',{x:L-8,y:Y(v)+4,'text-anchor':'end',
  'font-size':12},s);t.textContent=v;}
 let t=el('text',{x:L+W/2,y:T+H+36,'text-anchor':'middle','font-size':13},s);t.textContent=xl;
 t=el('text',{x:14,y:T+H/2,'text-anchor':'middle','font-size':13,transform:`rotate(-90 14 ${T+H/2})`},s);
  t.textContent=yl;return [X,Y];}
function drawMap(){const s=svg('map',760,560);const pts=[];for(const f of D.map)for(const p of f.xy)pts.push(p);
 if(!pts.length)return;const lat0=pts.reduce((a,p)=>a+p[1],0)/pts.length, k=Math.cos(lat0*Math.PI/180),
   R=6371008.8*Math.PI/180;
 const E=p=>(p[0]*k*R), N=p=>(p[1]*R);let e0=Infinity,e1=-Infinity,n0=Infinity,n1=-Infinity;for(const p of pts){
  e0=Math.min(e0,E(p));e1=Math.max(e1,E(p));n0=Math.min(n0,N(p));n1=Math.max(n1,N(p));}
 const W=720,H=500,sc=Math.min(W/((e1-e0)||1),H/((n1-n0)||1)),ox=20+(W-(e1-e0)*sc)/2,oy=30+(H-(n1-n0)*sc)/2;
 const P=p=>[ox+(E(p)-e0)*sc, oy+(n1-N(p))*sc];
 el('rect',{x:0,y:0,width:760,height:560,fill:'#fafafa'},s);
 for(const f of D.map){
  const d=f.xy.map((p,i)=>(i?'L':'M')+P(p).map(v=>v.toFixed(1)).join(',')).join('')+(f.closed?'Z':'');
  el('path',f.closed?{d:d,fill:f.hex,'fill-opacity':0.9,stroke:f.hex,'stroke-width':2,'stroke-linejoin':'round'}
   :{d:d,fill:'none',stroke:f.hex,'stroke-width':5,'stroke-linecap':'round'},s,f.tip);}
 let m=Math.pow(10,Math.floor(Math.log10((e1-e0||100)/4)));const bar=m*sc;
  el('line',{x1:20,x2:20+bar,y1:548,y2:548,stroke:'#222','stroke-width':3},s);
 const t=el('text',{x:24+bar,y:552,'font-size':12},s);t.textContent=`${m} m`;
  const n=el('text',{x:740,y:24,'font-size':14,'text-anchor':'end'},s);n.textContent='N ↑';}
function drawScatter(){const s=svg('scatter',760,420);const P=D.scatter;if(!P.length)return;
 const xs=P.map(p=>p[0]),ys=P.map(p=>p[1]);
 const x1=Math.max(...xs)*1.05||1,y1=Math.max(...ys)*1.1||1;const [X,Y]=axes(s,0,x1,0,y1,[70,20,660,330],D.scatter_x,
  D.scatter_y);
 for(const p of P)el('circle',{cx:X(p[0]),cy:Y(p[1]),r:3.5,fill:p[2],'fill-opacity':0.8},s,p[3]);
 if(D.fit&&D.fit.length){el('path',{d:D.fit.map((p,i)=>(i?'L':'M')+X(p[0]).toFixed(1)+','+Y(p[1]).toFixed(1)).join(''),
  fill:'none',stroke:'#222','stroke-width':1.5,'stroke-dasharray':'5 3'},s,D.fit_label);}}
function drawBars(){const s=svg('bars',760,420);const B=D.bars;if(!B.length)return;
 const x1=Math.max(...B.map(b=>b[1]))||1,y1=Math.max(...B.map(b=>b[2]))*1.1||1;
 const [X,Y]=axes(s,0,x1,0,y1,[70,20,660,330],D.bars_x,D.bars_y);for(const b of B)el('rect',{x:X(b[0]),y:Y(b[2]),
  width:Math.max(1,X(b[1])-X(b[0])-0.5),height:Y(0)-Y(b[2]),fill:b[3]},s,b[4]);
 for(const [v,l] of D.levels){if(v<y1){el('line',{x1:X(0),x2:X(x1),y1:Y(v),y2:Y(v),stroke:'#444',
  'stroke-dasharray':'2 3'},s);const t=el('text',{x:X(0)+4,y:Y(v)-3,'font-size':11,fill:'#444'},s);t.textContent=l;}}}
drawMap();drawScatter();drawBars();
document.body.setAttribute('data-drawn',[D.map.length,D.scatter.length,D.bars.length].join(','));
"""


#: Seed 001's comfort thresholds drawn across a_w plots, m/s².
_LEVELS = [[0.315, "0.315 not uncomfortable"], [0.63, "0.63 green / orange"], [1.6, "1.6 orange / red"]]


def write_page(
    path: Path,
    *,
    title: str,
    subtitle: str,
    map_items: list[dict[str, Any]],
    scatter: list[list[Any]],
    bars: list[list[Any]],
    summary: list[tuple[str, str]],
    notes: list[str],
    scatter_axes: tuple[str, str] = ("speed (km/h)", "a_w (m/s²)"),
    bars_axes: tuple[str, str] = ("distance along the ride (m)", "a_w per segment (m/s²)"),
    bars_title: str = "a_w along the ride",
    scatter_title: str = "a_w against speed",
    map_title: str = "The track, coloured by comfort",
    fit: list[list[float]] | None = None,
    fit_label: str = "",
    levels: list[list[Any]] | None = None,
) -> Path:
    """Write the page.

    ``map_items``: dicts with ``xy`` ((lon, lat) pairs), ``hex``, ``tip`` and ``closed`` (a cell) or
    not (a segment); ``scatter``: [x, y, hex, tip]; ``bars``: [x0, x1, y, hex, tip].
    """
    data = {
        "map": map_items,
        "scatter": scatter,
        "bars": bars,
        "scatter_x": scatter_axes[0],
        "scatter_y": scatter_axes[1],
        "bars_x": bars_axes[0],
        "bars_y": bars_axes[1],
        "fit": fit or [],
        "fit_label": fit_label,
        "levels": _LEVELS if levels is None else levels,
    }
    payload = json.dumps(finite(data), allow_nan=False, separators=(",", ":")).replace("</", "<\\/")
    legend = "".join(f'<span style="background:{COLOUR_HEX[c]}"></span>{c}' for c in ("green", "orange", "red"))
    rows = "".join(f"<tr><th>{html.escape(k)}</th><td>{html.escape(v)}</td></tr>" for k, v in summary)
    note_items = "".join(f"<li>{html.escape(n)}</li>" for n in notes)
    doc = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{html.escape(title)}</title><style>{_STYLE}</style></head>
<body>
<h1>{html.escape(title)}</h1>
<p>{html.escape(subtitle)}</p>
<div class="legend">seed 001 comfort colour (a_w, m/s²): {legend}
<span style="background:{COLOUR_HEX[""]}"></span>no figure</div>
<div class="grid">
<div class="card"><h2>{html.escape(map_title)}</h2><div id="map"></div></div>
<div class="card"><h2>{html.escape(scatter_title)}</h2><div id="scatter"></div></div>
<div class="card"><h2>{html.escape(bars_title)}</h2><div id="bars"></div></div>
<div class="card"><h2>Summary</h2><div class="scroll"><table>{rows}</table></div></div>
</div>
<h2>Notes</h2><ul class="notes">{note_items}</ul>
<script type="application/json" id="data">{payload}</script>
<script>{_SCRIPT}</script>
</body></html>
"""
    path.write_text(doc)
    return path
