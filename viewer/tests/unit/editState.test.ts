import { describe, expect, it } from 'vitest';
import {
  EditHistory, addFeatured, clearance, describePins, emptyEdits, moveChange, pinMove, pinPosition, pinSection, pinShape,
  removePin, setName, snap,
} from '../../src/editState';

describe('the studio edits', () => {
  it('snaps dragged places to a 0.25 m grid', () => {
    expect(snap(1.13)).toBe(1.25);
    expect(snap(-0.12)).toBe(-0);
    expect(snap(0.374)).toBe(0.25);
  });

  it('measures the clearance to the nearest other dancer', () => {
    const c = clearance([[0, 0], [1, 0], [3, 0]], 0, [0.7, 0]);
    expect(c.other).toBe(1);
    expect(c.distance).toBeCloseTo(0.3);
  });

  it('keeps one formation pin per count, with each dragged dancer once', () => {
    let d = pinPosition(emptyEdits(), 64, 'line', 3, 1.25, 0.5);
    d = pinPosition(d, 64, 'line', 3, 1.5, 0.5);
    d = pinPosition(d, 64, 'line', 1, -2, 0);
    expect(d.formations).toEqual([{ start_count: 64, shape: 'line', positions: [{ dancer: 1, x: -2, z: 0 }, { dancer: 3, x: 1.5, z: 0.5 }] }]);
    d = pinShape(d, 64, 'v');
    expect(d.formations).toEqual([{ start_count: 64, shape: 'v' }]);
  });

  it('moves a formation change by eights with its pins', () => {
    let d = pinPosition(emptyEdits(), 64, 'line', 2, 0, 1);
    d = moveChange(d, 64, 'line', 8);
    expect(d.formations).toEqual([{ start_count: 72, shape: 'line', positions: [{ dancer: 2, x: 0, z: 1 }] }]);
    d = moveChange(emptyEdits(), 32, 'arc', -8);
    expect(d.formations).toEqual([{ start_count: 24, shape: 'arc' }]);
  });

  it('undoes and redoes whole edits', () => {
    const h = new EditHistory(emptyEdits());
    h.apply((d) => pinMove(d, 2, 32, 'box_step'));
    h.apply((d) => setName(d, 1, 'Aki'));
    expect(h.current.dancers).toEqual([{ dancer: 1, name: 'Aki' }]);
    expect(h.undo().dancers).toBeUndefined();
    expect(h.undo()).toEqual(emptyEdits());
    expect(h.canUndo).toBe(false);
    expect(h.redo().moves).toEqual([{ dancer: 2, start_count: 32, move: 'box_step' }]);
    h.apply((d) => addFeatured(d, 96, 128, [4]));
    expect(h.canRedo).toBe(false);
  });

  it('lists pins in words and removes them', () => {
    let d = pinSection(emptyEdits(), 64, { label: 'chorus' });
    d = pinSection(d, 100, { boundary: false });
    expect(describePins(d).map((p) => p.text)).toEqual(['section chorus from count 64', 'no section boundary at count 100']);
    d = removePin(d, 'sections', 0);
    expect(d.sections).toEqual([{ start_count: 100, boundary: false }]);
  });
});
