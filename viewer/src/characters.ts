// The user's own characters (`gunbu generate|render --character model.vrm`, or one per dancer with
// --characters): VRM 0.x and 1.0 models loaded through @pixiv/three-vrm. scene.glb's mannequins
// keep dancing (hidden); every frame each VRM's normalized humanoid bones take the local rotations
// of the mannequin bones of the same VRM humanoid name (Gunbu's skeleton is a VRM T-pose facing
// +z, as the normalized rig is), and its hips the mannequin's position with the height scaled by
// the two hips heights: a taller avatar's hips are higher, and the stage positions stay.
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { VRMLoaderPlugin, VRMUtils, type VRM, type VRMHumanBoneName } from '@pixiv/three-vrm';
import { decodeBase64 } from './show';

export interface CharacterFiles {
  files: { name: string; base64: string }[];
  /** Which file each dancer wears (index into files), in dancer order. */
  dancers: number[];
}

export interface Dressed {
  vrm: VRM;
  /** The dancer's hips on the avatar, for the tag and the follow camera. */
  anchor: THREE.Object3D;
  /** VRM hips height over the mannequin's. */
  scale: number;
  version: '0' | '1';
}

export interface Wardrobe {
  /** Per dancer index: the avatar, or undefined for a dancer left in the mannequin. */
  dressed: (Dressed | undefined)[];
  /** Pose every avatar like its mannequin (call after the mannequins were posed). */
  update(dtS: number): void;
  /** World positions of a bone on dancer k's mannequin and avatar (for the tests), or null. */
  probe(k: number, bone: string): { mannequin: number[]; avatar: number[] } | null;
}

/** The characters the exporter put into the page (script#gunbu-characters), or null. */
export function readCharacters(doc: Document): CharacterFiles | null {
  const text = doc.getElementById('gunbu-characters')?.textContent?.trim();
  if (!text) return null;
  const parsed = JSON.parse(text) as CharacterFiles;
  return Array.isArray(parsed.files) && Array.isArray(parsed.dancers) ? parsed : null;
}

async function loadVrm(bytes: ArrayBuffer, name: string): Promise<VRM> {
  const loader = new GLTFLoader();
  loader.register((parser) => new VRMLoaderPlugin(parser));
  const gltf = await loader.parseAsync(bytes, '');
  const vrm = gltf.userData.vrm as VRM | undefined;
  if (!vrm) throw new Error(`${name} is not a VRM model`);
  VRMUtils.removeUnnecessaryVertices(vrm.scene);
  VRMUtils.combineSkeletons(vrm.scene);
  // VRM 0.x models face −z: turned round once here, their poses are mirrored in update().
  VRMUtils.rotateVRM0(vrm);
  // Skinned meshes far from their bind pose would be culled by their rest bounds.
  vrm.scene.traverse((o) => (o.frustumCulled = false));
  return vrm;
}

/** The mannequin bones under a dancer's node by VRM bone name (GLTFLoader's _N suffixes removed). */
function mannequinBones(body: THREE.Object3D): Map<string, THREE.Object3D> {
  const bones = new Map<string, THREE.Object3D>();
  body.traverse((o) => {
    if ((o as THREE.Bone).isBone) bones.set(o.name.replace(/_\d+$/, '').replace(/^dancer_\d+_/, ''), o);
  });
  return bones;
}

/** The mannequin's standing hips height: the bind pose of its first bone (the hips). */
function bindHipsHeight(body: THREE.Object3D): number {
  let height = 0.95;
  body.traverse((o) => {
    const mesh = o as THREE.SkinnedMesh;
    if (mesh.isSkinnedMesh && mesh.skeleton.boneInverses[0]) {
      height = new THREE.Matrix4().copy(mesh.skeleton.boneInverses[0]).invert().elements[13];
    }
  });
  return height;
}

/** Load the characters and put each dancer's into the scene, hiding that dancer's mannequin. */
export async function dressDancers(
  scene: THREE.Scene,
  bodies: (THREE.Object3D | undefined)[],
  files: CharacterFiles,
): Promise<Wardrobe> {
  const dressed: (Dressed | undefined)[] = [];
  const sources: (Map<string, THREE.Object3D> | undefined)[] = [];
  const links: { vrm: VRM; pairs: [THREE.Object3D, THREE.Object3D][]; hips: [THREE.Object3D, THREE.Object3D]; scale: number; flip: boolean }[] = [];
  for (let k = 0; k < bodies.length; k++) {
    const body = bodies[k];
    const file = files.files[files.dancers[k] ?? -1];
    const bytes = file ? decodeBase64(file.base64) : null;
    if (!body || !file || !bytes) {
      dressed.push(undefined);
      sources.push(undefined);
      continue;
    }
    // One parse per dancer: a VRM's humanoid, spring bones and expressions are not shared.
    const vrm = await loadVrm(bytes.buffer, file.name);
    const source = mannequinBones(body);
    sources.push(source);
    const hipsTarget = vrm.humanoid.getNormalizedBoneNode('hips');
    const hipsSource = source.get('hips');
    if (!hipsTarget || !hipsSource) throw new Error(`${file.name} has no humanoid hips`);
    vrm.scene.updateMatrixWorld(true);
    const scale = hipsTarget.getWorldPosition(new THREE.Vector3()).y / bindHipsHeight(body);
    const pairs: [THREE.Object3D, THREE.Object3D][] = [];
    for (const [name, bone] of source) {
      const target = vrm.humanoid.getNormalizedBoneNode(name as VRMHumanBoneName);
      if (target && name !== 'hips') pairs.push([bone, target]);
    }
    body.traverse((o) => {
      if ((o as THREE.Mesh).isMesh) o.visible = false;
    });
    scene.add(vrm.scene);
    const flip = vrm.meta?.metaVersion === '0';
    links.push({ vrm, pairs, hips: [hipsSource, hipsTarget], scale, flip });
    const anchor = vrm.humanoid.getRawBoneNode('hips') ?? hipsTarget;
    dressed.push({ vrm, anchor, scale, version: flip ? '0' : '1' });
  }
  return {
    dressed,
    update(dtS) {
      for (const { vrm, pairs, hips, scale, flip } of links) {
        // VRM 0.x: the same pose seen from the other side of the model (a half turn about y).
        const sx = flip ? -1 : 1;
        for (const [from, to] of [...pairs, hips]) {
          const q = from.quaternion;
          to.quaternion.set(sx * q.x, q.y, sx * q.z, q.w);
        }
        const p = hips[0].position;
        hips[1].position.set(sx * p.x, p.y * scale, sx * p.z);
        vrm.update(dtS);
      }
    },
    probe(k, bone) {
      const from = sources[k]?.get(bone);
      const to = dressed[k]?.vrm.humanoid.getRawBoneNode(bone as VRMHumanBoneName);
      if (!from || !to) return null;
      const at = (o: THREE.Object3D) => o.getWorldPosition(new THREE.Vector3()).toArray();
      return { mannequin: at(from), avatar: at(to) };
    },
  };
}
