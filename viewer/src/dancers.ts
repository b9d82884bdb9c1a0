// The dancers of scene.glb, posed by its one animation `show` at the show time; a number tag
// floats over each so that the counts called in rehearsal ("3 goes left") can be followed.
import * as THREE from 'three';
import { SimplifyModifier } from 'three/addons/modifiers/SimplifyModifier.js';
import type { Show, XZ } from './show';
import type { Quality } from './quality';
import type { Wardrobe } from './characters';

export interface DancerView {
  id: number;
  label: string;
  color: string;
  /** The object whose world position is the dancer's (the hips joint when the GLB has one). */
  anchor: THREE.Object3D;
  /** The dancer's whole body (hidden when another dancer is isolated). */
  body: THREE.Object3D;
  tag: THREE.Sprite;
  /** The dancer's own materials (cloned from the GLB), whose emissive the fake spots tint. */
  materials: (THREE.MeshLambertMaterial | THREE.MeshStandardMaterial)[];
}

export interface Troupe {
  dancers: DancerView[];
  /** Pose everything at show time t (seconds); `planned` moves the stand-ins when there is no GLB. */
  setTime(tS: number, planned: () => XZ[]): void;
  /** Full meshes for the dancers near the camera, coarse ones for the rest (see simplifyBodies). */
  chooseDetail(camera: THREE.Camera): void;
}

/**
 * The tag over a dancer: the number in a disc of the dancer's colour and, with `--names`, the name
 * on a dark pill beside it (the disc stays centred over the head, the name reads to its right).
 */
function numberTag(label: string, color: string, name?: string): THREE.Sprite {
  const size = 128;
  const font = 'bold 46px system-ui, sans-serif';
  const canvas = document.createElement('canvas');
  let g = canvas.getContext('2d')!;
  g.font = font;
  // The pill fits the name (at most three discs long), so a short name leaves no empty band.
  const textW = name ? Math.min(Math.ceil(g.measureText(name).width), size * 3) : 0;
  const width = name ? size + 10 + textW + 34 : size;
  canvas.width = width;
  canvas.height = size;
  g = canvas.getContext('2d')!;
  if (name) {
    g.fillStyle = 'rgba(10,10,16,0.78)';
    g.beginPath();
    g.roundRect(size / 2, 22, width - size / 2 - 4, size - 44, (size - 44) / 2);
    g.fill();
    g.fillStyle = '#ffffff';
    g.font = font;
    g.textAlign = 'left';
    g.textBaseline = 'middle';
    g.fillText(name, size + 10, size / 2 + 2, textW);
  }
  g.beginPath();
  g.arc(size / 2, size / 2, size / 2 - 6, 0, Math.PI * 2);
  g.fillStyle = color;
  g.fill();
  g.lineWidth = 8;
  g.strokeStyle = '#ffffff';
  g.stroke();
  g.fillStyle = '#ffffff';
  g.font = 'bold 64px system-ui, sans-serif';
  g.textAlign = 'center';
  g.textBaseline = 'middle';
  g.shadowColor = 'rgba(0,0,0,0.6)';
  g.shadowBlur = 6;
  g.fillText(String(Number(label) || label), size / 2, size / 2 + 3);
  const texture = new THREE.CanvasTexture(canvas);
  texture.colorSpace = THREE.SRGBColorSpace;
  const sprite = new THREE.Sprite(new THREE.SpriteMaterial({ map: texture, depthTest: false, fog: false }));
  sprite.scale.set(0.42 * (width / size), 0.42, 1);
  sprite.center.set(size / 2 / width, 0.5);
  sprite.renderOrder = 10;
  return sprite;
}

/** Within this distance of the camera a mannequin keeps its full mesh (the follow view). */
const FULL_DETAIL_M = 6;

/**
 * A coarser mesh for the mannequins seen from afar on a software renderer, where triangles, not
 * pixels, are what twelve dancers cost (about 30 ms a frame for 12 × 4.4k triangles in SwiftShader).
 * The simplifier (meshoptimizer) only collapses edges onto existing vertices, so the skin weights
 * stay valid. Each body keeps both meshes in userData.detail; Troupe.chooseDetail switches them.
 */
export async function simplifyBodies(glbScene: THREE.Object3D, show: Show, keep: number): Promise<void> {
  if (keep >= 1) return;
  const modifier = new SimplifyModifier();
  const done = new Map<THREE.BufferGeometry, THREE.BufferGeometry>();
  for (const d of show.dancers) {
    const meshes: THREE.Mesh[] = [];
    glbScene.getObjectByName(d.node)?.traverse((o) => {
      const mesh = o as THREE.Mesh;
      if (mesh.isMesh && mesh.geometry.index && mesh.geometry.index.count / 3 > 500) meshes.push(mesh);
    });
    for (const mesh of meshes) {
      const full = mesh.geometry;
      let coarse = done.get(full);
      if (!coarse) {
        const n = full.getAttribute('position').count;
        coarse = await modifier.modify(full, Math.floor(n * (1 - keep)));
        done.set(full, coarse);
      }
      mesh.userData.detail = { full, coarse };
      mesh.geometry = coarse;
    }
  }
}

/**
 * The dancer's hips joint. scene.glb names the joints with the plain VRM bone names (`hips`, which
 * GLTFLoader makes unique as `hips_1`, `hips_2`, …) under the dancer's node; older files and the
 * viewer's fixture used `dancer_NN_hips`.
 */
function hipsOf(body: THREE.Object3D, node: string): THREE.Object3D | undefined {
  return body.children.find((c) => c.name === `${node}_hips` || /^hips(_\d+)?$/.test(c.name));
}

/** A simple capsule stand-in, used only when the page carries no scene.glb. */
function standIn(color: string): THREE.Object3D {
  const body = new THREE.Mesh(
    new THREE.CapsuleGeometry(0.2, 1.1, 4, 12),
    new THREE.MeshStandardMaterial({ color, roughness: 0.6 }),
  );
  body.position.y = 0.85;
  const root = new THREE.Group();
  root.add(body);
  return root;
}

/** A Lambert material that keeps what a glTF PBR material shows: colour, texture, alpha mask. */
function lambertLike(m: THREE.MeshStandardMaterial): THREE.MeshLambertMaterial {
  return new THREE.MeshLambertMaterial({
    name: m.name,
    color: m.color,
    map: m.map,
    alphaMap: m.alphaMap,
    alphaTest: m.alphaTest,
    transparent: m.transparent,
    opacity: m.opacity,
    side: m.side,
    vertexColors: m.vertexColors,
    emissive: m.emissive,
    emissiveMap: m.emissiveMap,
  });
}

/**
 * Give a dancer materials of their own (so a spot can tint one dancer), as Lambert when the
 * quality level has no PBR: mannequins in flat colours look the same and cost far less per pixel.
 */
function ownMaterials(root: THREE.Object3D, pbr: boolean): DancerView['materials'] {
  const own: DancerView['materials'] = [];
  root.traverse((o) => {
    const mesh = o as THREE.Mesh;
    if (!mesh.isMesh) return;
    const convert = (m: THREE.Material) => {
      const std = m as THREE.MeshStandardMaterial;
      const next = pbr || !std.isMeshStandardMaterial ? (m.clone() as THREE.MeshStandardMaterial) : lambertLike(std);
      if ('emissive' in next) own.push(next);
      return next;
    };
    mesh.material = Array.isArray(mesh.material) ? mesh.material.map(convert) : convert(mesh.material);
  });
  return own;
}

export function createTroupe(
  scene: THREE.Scene,
  show: Show,
  gltf: { scene: THREE.Group; animations: THREE.AnimationClip[] } | null,
  quality: Quality,
  wardrobe: Wardrobe | null = null,
): Troupe {
  const dancers: DancerView[] = [];
  const standIns: THREE.Object3D[] = [];
  // How far above the hips the tag floats: 1 m on the mannequin, scaled with an avatar's height.
  const tagAbove: number[] = [];
  for (const [i, d] of show.dancers.entries()) {
    let anchor: THREE.Object3D | undefined;
    let body = gltf?.scene.getObjectByName(d.node);
    if (body) anchor = hipsOf(body, d.node) ?? body;
    const avatar = wardrobe?.dressed[i];
    tagAbove.push(avatar ? avatar.scale : 1.0);
    if (body && avatar) {
      anchor = avatar.anchor;
      body = avatar.vrm.scene;
    }
    if (!body || !anchor) {
      body = standIn(d.color);
      scene.add(body);
      standIns.push(body);
      anchor = body;
    }
    const tag = numberTag(d.label, d.color, d.name);
    scene.add(tag);
    dancers.push({ id: d.id, label: d.label, color: d.color, anchor, body, tag, materials: ownMaterials(body, quality.pbr) });
  }

  let mixer: THREE.AnimationMixer | null = null;
  let action: THREE.AnimationAction | null = null;
  if (gltf) {
    const clip = THREE.AnimationClip.findByName(gltf.animations, 'show') ?? gltf.animations[0];
    if (clip) {
      mixer = new THREE.AnimationMixer(gltf.scene);
      action = mixer.clipAction(clip);
      action.play();
    }
  }

  const world = new THREE.Vector3();
  const eye = new THREE.Vector3();
  let lastS = 0;
  const bodies = dancers.map((d) => {
    const meshes: THREE.Mesh[] = [];
    const node = gltf?.scene.getObjectByName(show.dancers[dancers.indexOf(d)].node);
    node?.traverse((o) => {
      if ((o as THREE.Mesh).isMesh && o.userData.detail) meshes.push(o as THREE.Mesh);
    });
    return meshes;
  });
  return {
    dancers,
    chooseDetail(camera) {
      camera.getWorldPosition(eye);
      dancers.forEach((d, i) => {
        if (bodies[i].length === 0) return;
        d.anchor.getWorldPosition(world);
        const near = world.distanceTo(eye) < FULL_DETAIL_M;
        for (const mesh of bodies[i]) {
          const detail = mesh.userData.detail as { full: THREE.BufferGeometry; coarse: THREE.BufferGeometry };
          const wanted = near ? detail.full : detail.coarse;
          if (mesh.geometry !== wanted) mesh.geometry = wanted;
        }
      });
    },
    setTime(tS, planned) {
      if (mixer && action) {
        // Scrub: the action's time is set from the show clock, never advanced on its own.
        action.time = Math.min(Math.max(tS, 0), action.getClip().duration - 1e-4);
        mixer.update(0);
      }
      // Spring bones (hair, skirts) move on by the time since the last frame; a seek is one step.
      wardrobe?.update(Math.min(Math.max(tS - lastS, 0), 0.1));
      lastS = tS;
      if (standIns.length > 0) {
        const xz = planned();
        standIns.forEach((body, i) => body.position.set(xz[i][0], 0, xz[i][1]));
      }
      for (const [i, d] of dancers.entries()) {
        d.anchor.updateWorldMatrix(true, false);
        d.anchor.getWorldPosition(world);
        // Standing hips are about 1 m up; the tag floats above the head.
        const headTop = standIns.length > 0 ? 2.0 : world.y + tagAbove[i];
        d.tag.position.set(world.x, headTop, world.z);
      }
    },
  };
}
