/**
 * A character and its motion as binary glTF (three.js GLTFExporter), so the decoded motion
 * opens in Blender: bones become nodes, the capsules ride on them, the clip is exported with
 * linear keys (the viewer's discrete keys are for frame-exact playback only).
 */
import * as THREE from 'three';
import { GLTFExporter } from 'three/addons/exporters/GLTFExporter.js';
import { motionAnimationClip } from './motion-animation.ts';
import type { RiggedCharacter } from './rigged-character.ts';

export async function characterToGlb(character: RiggedCharacter, name: string): Promise<ArrayBuffer> {
  const clip = motionAnimationClip(character.currentMotion, character.names, character.frameRate, THREE.InterpolateLinear);
  clip.name = name;
  // Export at the origin, not where the side-by-side layout put it.
  const placed = character.object.position.clone();
  character.object.position.set(0, 0, 0);
  character.object.name = name;
  try {
    const result = await new GLTFExporter().parseAsync(character.object, { binary: true, animations: [clip] });
    if (!(result instanceof ArrayBuffer)) throw new Error('glTF exporter returned JSON instead of a binary file');
    return result;
  } finally {
    character.object.position.copy(placed);
  }
}
