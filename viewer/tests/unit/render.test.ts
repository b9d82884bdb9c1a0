import { describe, expect, it } from 'vitest';
import { frameCount, renderOptions, videoBitrate } from '../../src/render';

describe('render mode options', () => {
  it('is off without render=1', () => {
    expect(renderOptions('?width=1280')).toBeNull();
  });

  it('reads size, rate, camera and capture, with JPEG unless H.264 is asked for', () => {
    const o = renderOptions('?render=1&width=1920&height=1080&fps=25&camera=follow:3&capture=h264');
    expect(o).toMatchObject({ width: 1920, height: 1080, fps: 25, camera: 'follow', follow: 2, capture: 'h264' });
    expect(renderOptions('?render=1')).toMatchObject({ width: 1280, height: 720, fps: 30, camera: 'audience', capture: 'jpeg' });
    expect(renderOptions('?render=1&capture=vp9')?.capture).toBe('jpeg');
  });

  it('counts the frames of a show and sizes the H.264 stream by its pixels', () => {
    expect(frameCount(10, 30)).toBe(300);
    expect(frameCount(0, 30)).toBe(1);
    expect(videoBitrate(1280, 720, 30)).toBe(3_317_760);
    expect(videoBitrate(1920, 1080, 30)).toBeGreaterThan(2 * videoBitrate(1280, 720, 30));
    expect(videoBitrate(16, 16, 1)).toBe(1_000_000);
  });
});
