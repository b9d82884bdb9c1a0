// Camera presets: audience (front of house), behind (the same framing from upstage, the view the
// dancers have of their own group), top-down (the formation view), orbit (free, with
// OrbitControls), follow (behind a dancer's shoulder from the audience side) and cuts (the
// scene.glb's camera_sections node, which the show animation cuts to a shot of the group at every
// section).
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import type { Show } from './show';
import type { DancerView } from './dancers';

export type CameraMode = 'audience' | 'behind' | 'top' | 'orbit' | 'follow' | 'cuts';

export interface CameraRig {
  readonly mode: CameraMode;
  readonly followed: number;
  set(mode: CameraMode, dancerIndex?: number): void;
  update(dtS: number): void;
}

export function createCameraRig(
  camera: THREE.PerspectiveCamera,
  dom: HTMLElement,
  show: Show,
  dancers: DancerView[],
  sectionCamera: THREE.Object3D | null = null,
): CameraRig {
  const w = show.stage.width_m;
  const d = show.stage.depth_m;
  const controls = new OrbitControls(camera, dom);
  controls.enableDamping = true;
  controls.maxPolarAngle = Math.PI * 0.495;
  controls.minDistance = 2;
  controls.maxDistance = 40;
  controls.enabled = false;

  const presetFor = (m: 'audience' | 'behind' | 'top') => {
    const halfFov = THREE.MathUtils.degToRad(camera.fov / 2);
    if (m === 'audience' || m === 'behind') {
      // Far enough back that the stage width fits the view, at eye height a few rows up.
      const fit = (w * 0.6) / (Math.tan(halfFov) * camera.aspect);
      const side = m === 'audience' ? 1 : -1;
      return { pos: new THREE.Vector3(0, 3.4, side * (d / 2 + Math.max(fit, 7))), look: new THREE.Vector3(0, 0.8, 0) };
    }
    // High enough that the whole floor fits, tilted a little so the front edge reads as "down".
    const fit = Math.max(d * 0.62 / Math.tan(halfFov), (w * 0.6) / (Math.tan(halfFov) * camera.aspect));
    return { pos: new THREE.Vector3(0, fit + 1, d * 0.18), look: new THREE.Vector3(0, 0, 0) };
  };

  let mode: CameraMode = 'audience';
  let followed = 0;
  const focus = new THREE.Vector3();
  const target = new THREE.Vector3();
  const wanted = new THREE.Vector3();

  const place = (pos: THREE.Vector3, look: THREE.Vector3) => {
    camera.position.copy(pos);
    target.copy(look);
    camera.lookAt(target);
  };

  const rig: CameraRig = {
    get mode() {
      return mode;
    },
    get followed() {
      return followed;
    },
    set(next, dancerIndex) {
      mode = next;
      controls.enabled = next === 'orbit';
      if (next === 'audience' || next === 'behind' || next === 'top') {
        const p = presetFor(next);
        place(p.pos, p.look);
      }
      if (next === 'orbit') {
        controls.target.copy(target);
        controls.update();
      }
      if (next === 'follow') {
        followed = Math.min(Math.max(dancerIndex ?? followed, 0), Math.max(dancers.length - 1, 0));
        const dv = dancers[followed];
        if (dv) {
          dv.anchor.getWorldPosition(focus);
          camera.position.set(focus.x * 0.85, 2.8, focus.z + 6);
        }
      }
    },
    update(dtS) {
      if (mode === 'orbit') controls.update();
      if (mode === 'cuts' && sectionCamera) {
        // The mixer has moved the node to the current section's shot: look through it.
        sectionCamera.updateWorldMatrix(true, false);
        sectionCamera.getWorldPosition(camera.position);
        sectionCamera.getWorldQuaternion(camera.quaternion);
      }
      if (mode === 'follow' && dancers[followed]) {
        dancers[followed].anchor.getWorldPosition(focus);
        wanted.set(focus.x * 0.85, 2.8, focus.z + 6);
        // Critically damped-ish follow: smooth on travel, never lagging more than a step.
        const k = 1 - Math.exp(-dtS * 4);
        camera.position.lerp(wanted, k);
        target.lerp(focus.setY(1.0), k);
        camera.lookAt(target);
      }
      if (mode === 'audience' || mode === 'behind' || mode === 'top') camera.lookAt(target);
    },
  };
  rig.set('audience');
  return rig;
}
