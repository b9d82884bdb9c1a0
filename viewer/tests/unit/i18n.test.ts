import { describe, expect, it } from 'vitest';
import { setLang, tf } from '../../src/i18n';

describe('studio readouts in the page language', () => {
  it('fills the values into the sentence of each language', () => {
    setLang('en');
    expect(tf('formationFrom', { f: 'v', c: 64 })).toBe('formation v from count 64');
    setLang('ja');
    expect(tf('formationFrom', { f: 'v', c: 64 })).toBe('フォーメーション v（カウント 64 から）');
    expect(tf('dancerAtCount', { k: 2, c: 51, m: 'step', r: 'unison' })).toContain('ダンサー 2');
    setLang('en');
  });
});
