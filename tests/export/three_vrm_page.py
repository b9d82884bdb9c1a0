"""A page in headless Chromium with three.js, @pixiv/three-vrm and @pixiv/three-vrm-animation from
viewer/node_modules (served through Playwright's routing, not a web server), to check our VRM and
VRMA files with the libraries that VTubers' tools use."""

from __future__ import annotations

import mimetypes
import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from gunbu.export.video import CHROMIUM_ARGS

REPO = Path(__file__).resolve().parents[2]
MODULES = REPO / "viewer" / "node_modules"
ORIGIN = "http://gunbu.test"

PAGE = """<!doctype html><html><body>
<script type="importmap">{"imports": {
  "three": "/m/three/build/three.module.js",
  "three/addons/": "/m/three/examples/jsm/",
  "@pixiv/three-vrm": "/m/@pixiv/three-vrm/lib/three-vrm.module.js",
  "@pixiv/three-vrm-animation": "/m/@pixiv/three-vrm-animation/lib/three-vrm-animation.module.js"
}}</script>
<script type="module">
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { VRMLoaderPlugin, VRMUtils } from '@pixiv/three-vrm';
import { VRMAnimationLoaderPlugin, createVRMAnimationClip } from '@pixiv/three-vrm-animation';
const loader = new GLTFLoader();
loader.register((p) => new VRMLoaderPlugin(p));
loader.register((p) => new VRMAnimationLoaderPlugin(p));
// Play the VRMA on the VRM at each time; report normalized bone rotations and the hips' world position.
window.play = async (vrmUrl, vrmaUrl, times, bones) => {
  const vrm = (await loader.loadAsync(vrmUrl)).userData.vrm;
  VRMUtils.rotateVRM0(vrm);
  const anims = (await loader.loadAsync(vrmaUrl)).userData.vrmAnimations;
  const clip = createVRMAnimationClip(anims[0], vrm);
  const mixer = new THREE.AnimationMixer(vrm.scene);
  mixer.clipAction(clip).play();
  const out = [];
  for (const t of times) {
    mixer.setTime(t);
    vrm.update(0);
    vrm.scene.updateMatrixWorld(true);
    const hips = vrm.humanoid.getRawBoneNode('hips').getWorldPosition(new THREE.Vector3());
    out.push({ hips: hips.toArray(), bones: Object.fromEntries(bones.map((b) =>
      [b, vrm.humanoid.getNormalizedBoneNode(b).quaternion.toArray()])) });
  }
  return { frames: out, duration: clip.duration, tracks: clip.tracks.length, metaVersion: vrm.meta.metaVersion,
           restHipsY: anims[0].restHipsPosition.y };
};
window.ready = true;
</script></body></html>"""


def three_vrm_missing() -> str | None:
    if not shutil.which("chromium"):
        return "needs Debian's chromium (scripts/sysdeps.sh test)"
    if not (MODULES / "@pixiv" / "three-vrm-animation").is_dir():
        return "needs viewer/node_modules with @pixiv/three-vrm (cd viewer && npm ci)"
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "needs playwright (pip install '.[video]')"
    return None


@contextmanager
def three_vrm_page(files: dict[str, Path]) -> Iterator[Any]:
    """The page, with ``files`` served at ``/f/<name>``; yields the Playwright page."""
    from playwright.sync_api import sync_playwright

    def serve(route: Any) -> None:
        path = route.request.url[len(ORIGIN) :].split("?")[0]
        if path == "/":
            route.fulfill(body=PAGE, content_type="text/html")
        elif path.startswith("/m/") and (MODULES / path[3:]).is_file():
            mime = mimetypes.guess_type(path)[0] or "application/octet-stream"
            route.fulfill(
                body=(MODULES / path[3:]).read_bytes(), content_type=mime.replace("text/x-", "text/")
            )
        elif path.startswith("/f/") and path[3:] in files:
            route.fulfill(body=files[path[3:]].read_bytes(), content_type="application/octet-stream")
        else:
            route.fulfill(status=404, body="")

    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=shutil.which("chromium"), args=list(CHROMIUM_ARGS))
        try:
            page = browser.new_page()
            page.route(f"{ORIGIN}/**", serve)
            page.goto(f"{ORIGIN}/")
            page.wait_for_function("() => window.ready === true", timeout=60_000)
            yield page
        finally:
            browser.close()
