"""A self-contained HTML page of a meshcat scene: meshcat's viewer script inlined and the scene's
commands embedded (msgpack, base64), so the page opens in a browser from a file, with no server
and no network. ``#t=0.5`` in its address shows the animation paused at simulated time 0.5 s."""
import base64
import os

_TEMPLATE = """<!DOCTYPE html>
<html>
<head><meta charset="utf-8"><title>{title}</title>
<style>
  body {{ margin: 0; }}
  #meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
  #flexdyn-label {{ position: absolute; left: 12px; bottom: 10px; font: 14px sans-serif; color: #222;
                    background: rgba(255,255,255,0.7); padding: 4px 8px; border-radius: 4px; }}
</style></head>
<body>
<div id="meshcat-pane"></div>
<div id="flexdyn-label">{label}</div>
<script>{viewer_js}</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
var commands = {commands};
for (var k = 0; k < commands.length; ++k) {{
  var raw = atob(commands[k]), bytes = new Uint8Array(raw.length);
  for (var i = 0; i < raw.length; ++i) bytes[i] = raw.charCodeAt(i);
  viewer.handle_command_bytearray(bytes);
}}
var T0 = {t0}, SPEED = {speed}, LABEL = {label_js};
var label = document.getElementById("flexdyn-label");
var seek = window.location.hash.match(/t=([-+0-9.eE]+)/);
if (seek && viewer.animator.actions.length) {{
  viewer.animator.pause();
  viewer.animator.seek((parseFloat(seek[1]) - T0) / SPEED);
}}
function show_time() {{
  var a = viewer.animator.actions;
  if (a.length) label.textContent = LABEL + "   t = " + (T0 + a[0].time * SPEED).toFixed(3) + " s";
  window.requestAnimationFrame(show_time);
}}
show_time();
</script>
</body>
</html>
"""


def viewer_script():
    """meshcat's viewer bundle (main.min.js) from the installed meshcat package."""
    import meshcat

    path = os.path.join(os.path.dirname(meshcat.__file__), "viewer", "dist", "main.min.js")
    with open(path, encoding="utf-8") as f:
        return f.read()


def page(commands, title="flexdyn", label="", t0=0.0, speed=1.0):
    """The HTML text of a scene given as meshcat command objects (each with .lower())."""
    import json

    import umsgpack

    packed = [base64.b64encode(umsgpack.packb(c.lower())).decode("ascii") for c in commands]
    js = viewer_script().replace("</script>", "<\\/script>")
    return _TEMPLATE.format(title=title, label=label, label_js=json.dumps(label), viewer_js=js,
                            commands=json.dumps(packed), t0=repr(float(t0)), speed=repr(float(speed)))
