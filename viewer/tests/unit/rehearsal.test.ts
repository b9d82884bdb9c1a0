import { describe, expect, it } from 'vitest';
import {
  SPEEDS,
  dancerCall,
  eightIndexAt,
  eightsLoop,
  loopJump,
  moveAt,
  movesByDancer,
  nextFocus,
  sectionLoop,
  slowerSpeed,
  stepCount,
} from '../../src/rehearsal';
import { detectLang, sectionName, setLang, t } from '../../src/i18n';
import { steadyMusic, twoDancerShow } from './helpers';

describe('rehearsal speeds', () => {
  it('offers 0.25×, 0.5×, 0.75× and 1×', () => {
    expect([...SPEEDS]).toEqual([0.25, 0.5, 0.75, 1]);
  });
  it('steps down one speed at a time and wraps from the slowest to full speed', () => {
    expect(slowerSpeed(1)).toBe(0.75);
    expect(slowerSpeed(0.75)).toBe(0.5);
    expect(slowerSpeed(0.5)).toBe(0.25);
    expect(slowerSpeed(0.25)).toBe(1);
    expect(slowerSpeed(1.3)).toBe(1);
  });
});

describe('loops', () => {
  // 32 counts of 0.5 s from 1 s: eights at 1, 5, 9, 13 s; intro is eight 1, the chorus eights 2–4.
  const music = steadyMusic(32);

  it('loops eights A–B from the start of A to the end of B, in either order', () => {
    expect(eightsLoop(music, 1, 2)).toEqual({ startS: 5, endS: 13, firstEight: 1, lastEight: 2 });
    expect(eightsLoop(music, 2, 1)).toEqual(eightsLoop(music, 1, 2));
  });
  it('ends a loop over the last eight at the song end and clamps eights outside the song', () => {
    expect(eightsLoop(music, 3, 9)).toMatchObject({ startS: 13, endS: music.duration_s, lastEight: 3 });
    expect(eightsLoop({ ...music, eights: [] }, 0, 1)).toBeNull();
  });
  it('loops the section sounding, on its eights', () => {
    expect(sectionLoop(music, 2)).toMatchObject({ startS: 1, endS: 5, firstEight: 0, lastEight: 0 });
    expect(sectionLoop(music, 10)).toMatchObject({ startS: 5, endS: music.duration_s, firstEight: 1, lastEight: 3 });
  });
  it('jumps back at the end of the range and into it from outside, else lets the clock run', () => {
    const loop = eightsLoop(music, 1, 1)!;
    expect(loopJump(loop, 6)).toBeNull();
    expect(loopJump(loop, 9)).toBe(5);
    expect(loopJump(loop, 2)).toBe(5);
    expect(loopJump(null, 9)).toBeNull();
  });
  it('finds the eight at a time', () => {
    expect(eightIndexAt(music, 0)).toBe(0);
    expect(eightIndexAt(music, 5)).toBe(1);
    expect(eightIndexAt(music, 8.99)).toBe(1);
  });
});

describe('one count at a time', () => {
  const counts = steadyMusic(16).counts_s; // 1, 1.5, 2, …
  it('steps forward to the next count', () => {
    expect(stepCount(counts, 1.2, 1)).toBe(1.5);
    expect(stepCount(counts, 1.5, 1)).toBe(2);
  });
  it('steps back to the count sounding, or the one before when on a count', () => {
    expect(stepCount(counts, 1.7, -1)).toBe(1.5);
    expect(stepCount(counts, 1.5, -1)).toBe(1);
  });
  it('stays inside the counts', () => {
    expect(stepCount(counts, 0, -1)).toBe(1);
    expect(stepCount(counts, 0, 1)).toBe(1);
    expect(stepCount(counts, 99, 1)).toBe(counts[counts.length - 1]);
  });
});

describe('moves and names', () => {
  const show = {
    ...twoDancerShow(),
    moves: [
      { dancer: 1, move: 'knee_bounce', start_count: 8, end_count: 16, role: 'fill', reason: '' },
      { dancer: 1, move: 'step_touch', start_count: 0, end_count: 8, role: 'unison', reason: '' },
      { dancer: 2, move: 'wave', start_count: 4, end_count: 6, role: 'featured', reason: '' },
    ],
  };
  const by = movesByDancer(show);
  it('finds the move a dancer dances at a count', () => {
    expect(moveAt(by.get(1), 3)?.move).toBe('step_touch');
    expect(moveAt(by.get(1), 8)?.move).toBe('knee_bounce');
    expect(moveAt(by.get(2), 7)).toBeNull();
    expect(moveAt(by.get(3), 7)).toBeNull();
  });
  it('calls a dancer by number and name', () => {
    expect(dancerCall({ label: '01', name: 'Aki' })).toBe('1 Aki');
    expect(dancerCall({ label: '02' })).toBe('2');
  });
  it('cycles the focus on one dancer: highlight, isolate, everyone', () => {
    const a = nextFocus(null, 2);
    expect(a).toEqual({ dancer: 2, mode: 'highlight' });
    const b = nextFocus(a, 2);
    expect(b).toEqual({ dancer: 2, mode: 'isolate' });
    expect(nextFocus(b, 2)).toBeNull();
    expect(nextFocus(b, 0)).toEqual({ dancer: 0, mode: 'highlight' });
  });
});

describe('language', () => {
  it('takes ?lang first, then the page the exporter wrote, then the browser', () => {
    expect(detectLang('?lang=ja', 'en', ['en-GB'])).toBe('ja');
    expect(detectLang('', 'ja', ['en-GB'])).toBe('ja');
    expect(detectLang('', null, ['ja-JP', 'en'])).toBe('ja');
    expect(detectLang('', null, ['en-US', 'ja'])).toBe('en');
    expect(detectLang('?lang=en', null, ['ja'])).toBe('en');
  });
  it('names sections and buttons in Japanese', () => {
    setLang('ja');
    expect(sectionName('chorus')).toBe('サビ');
    expect(sectionName('A')).toBe('Aメロ');
    expect(sectionName('interlude')).toBe('間奏');
    expect(t('mirror')).toBe('鏡');
    setLang('en');
    expect(sectionName('chorus')).toBe('chorus');
    expect(t('mirror')).toBe('mirror');
  });
});
