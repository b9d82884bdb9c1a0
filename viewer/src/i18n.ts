// The viewer's words in English and Japanese: a small table per language, no framework. The page
// speaks Japanese when the URL says ?lang=ja, when `gunbu … --lang ja` wrote it (<html lang="ja">
// with data-gunbu-lang), or when the browser's language is ja*.

export type Lang = 'en' | 'ja';

const EN = {
  loading: 'Loading the show…',
  dancers: 'dancers',
  dancer: 'dancer',
  audience: 'audience',
  top: 'top',
  orbit: 'orbit',
  follow: 'follow',
  cuts: 'cuts',
  behind: 'behind',
  mirror: 'mirror',
  loopSection: 'loop section',
  loopA: 'A',
  loopB: 'B',
  loopOff: 'no loop',
  loopOf: 'loop: eights',
  stepBack: 'one count back',
  stepForward: 'one count forward',
  speed: 'rehearsal speed',
  countIn: 'count-in',
  eight: 'eight',
  audienceLabel: 'AUDIENCE',
  mirrorLabel: 'MIRROR',
  noMove: '—',
  focusHelp: 'click: highlight, again: isolate, again: everyone',
  helpTitle: 'Keyboard',
  helpPlay: 'play / pause',
  helpEight: 'one eight back / forward',
  helpCount: 'one count back / forward (pauses)',
  helpFollow: 'follow dancer 1–9',
  helpAudience: 'audience view',
  helpTop: 'top-down view',
  helpBehind: 'from behind the group',
  helpMirror: 'mirror (the audience view flipped, as in the studio mirror)',
  helpOrbit: 'orbit (drag to turn, wheel to zoom)',
  helpCuts: "cuts: each section's shot of the group",
  helpSpeed: 'rehearsal speed 1× → 0.75× → 0.5× → 0.25×',
  helpLoop: 'loop the section / set A, set B (a range of eights) / loop off',
  helpHelp: 'this help (esc closes)',
  helpNote: 'Click the timeline to jump to a section. The big number is the count in the eight (1–8). Click a dancer in the list to highlight, again to isolate.',
  noSound: 'The sound of this show cannot be played in this browser: playing without sound.',
  noAudio: 'No sound in this show: playing on the viewer’s own clock.',
  studio: 'Studio',
  undo: '↶ undo',
  redo: '↷ redo',
  replan: 're-plan',
  preview3d: '3D preview',
  save: 'save',
  earlier: '◀ change 1 eight earlier',
  later: 'later ▶',
  movePlaceholder: 'move for this eight…',
  swapMove: 'swap move',
  featureDancer: 'feature dancer',
  unison: 'unison',
  labelSection: 'label section',
  boundaryHere: 'boundary here',
  joinPrevious: 'join with previous',
  fromThisEight: 'from this eight, for',
  eightsColon: 'eights:',
  names: 'Names',
  pins: 'Pins',
  namePlaceholder: 'name',
  editModeHello: 'edit mode: drag dancers, pick shapes, swap moves; every edit is planned again',
  planning: 'planning…',
  saving: 'saving…',
  formationFrom: 'formation {f} from count {c}',
  pinnedBy: ' (pinned by {p})',
  dancerAtCount: 'dancer {k} at count {c}: {m} ({r})',
  pinnedByComma: ', pinned by {p}',
};

export type Key = keyof typeof EN;

const JA: Record<Key, string> = {
  loading: 'ショーを読み込み中…',
  dancers: '人',
  dancer: 'ダンサー',
  audience: '客席',
  top: '真上',
  orbit: '自由視点',
  follow: '追従',
  cuts: 'カット',
  behind: '後ろから',
  mirror: '鏡',
  loopSection: 'セクションをループ',
  loopA: 'A',
  loopB: 'B',
  loopOff: 'ループ解除',
  loopOf: 'ループ: エイト',
  stepBack: '1カウント戻る',
  stepForward: '1カウント進む',
  speed: '練習速度',
  countIn: 'カウントイン',
  eight: 'エイト',
  audienceLabel: '客席',
  mirrorLabel: '鏡',
  noMove: '—',
  focusHelp: 'クリック: 強調、もう一度: 一人だけ、もう一度: 全員',
  helpTitle: 'キーボード',
  helpPlay: '再生 / 一時停止',
  helpEight: '1エイト戻る / 進む',
  helpCount: '1カウント戻る / 進む(一時停止)',
  helpFollow: 'ダンサー1〜9を追う',
  helpAudience: '客席から',
  helpTop: '真上から',
  helpBehind: 'グループの後ろから',
  helpMirror: '鏡(客席の眺めを左右反転、鏡の前の練習用)',
  helpOrbit: '自由視点(ドラッグで回転、ホイールでズーム)',
  helpCuts: 'カット: セクションごとのグループのショット',
  helpSpeed: '練習速度 1× → 0.75× → 0.5× → 0.25×',
  helpLoop: 'セクションをループ / A を設定、B を設定(エイトの範囲) / ループ解除',
  helpHelp: 'このヘルプ(esc で閉じる)',
  helpNote: 'タイムラインをクリックするとそのセクションへ。大きな数字はエイトの中のカウント(1〜8)。リストのダンサーをクリックで強調、もう一度で一人だけ表示。',
  noSound: 'このブラウザではショーの音を再生できません: 音なしで再生します。',
  noAudio: 'このショーには音がありません: ビューアの時計で再生します。',
  studio: 'スタジオ',
  undo: '↶ 元に戻す',
  redo: '↷ やり直す',
  replan: '再計画',
  preview3d: '3Dプレビュー',
  save: '保存',
  earlier: '◀ 変わり目を1エイト早く',
  later: '遅く ▶',
  movePlaceholder: 'このエイトの振り…',
  swapMove: '振りを替える',
  featureDancer: 'ダンサーを前に',
  unison: 'ユニゾン',
  labelSection: 'セクション名を付ける',
  boundaryHere: 'ここで区切る',
  joinPrevious: '前とつなげる',
  fromThisEight: 'このエイトから',
  eightsColon: 'エイト:',
  names: '名前',
  pins: 'ピン',
  namePlaceholder: '名前',
  editModeHello: '編集モード: ダンサーをドラッグ、形を選ぶ、振りを替える。編集のたびに計画し直します',
  planning: '計画中…',
  saving: '保存中…',
  formationFrom: 'フォーメーション {f}（カウント {c} から）',
  pinnedBy: '（{p} で固定）',
  dancerAtCount: 'ダンサー {k}・カウント {c}: {m}（{r}）',
  pinnedByComma: '、{p} で固定',
};

/** Section labels (show.json music.sections[].label) as Japanese choreographers name them. */
const SECTIONS_JA: Record<string, string> = {
  intro: 'イントロ',
  A: 'Aメロ',
  B: 'Bメロ',
  C: 'Cメロ',
  chorus: 'サビ',
  bridge: 'ブリッジ',
  interlude: '間奏',
  outro: 'アウトロ',
};

/** The page's language from the URL, the page the exporter wrote, then the browser. */
export function detectLang(search: string, htmlLang: string | null, browser: readonly string[]): Lang {
  const asked = new URLSearchParams(search).get('lang');
  if (asked) return asked.toLowerCase().startsWith('ja') ? 'ja' : 'en';
  if (htmlLang) return htmlLang.toLowerCase().startsWith('ja') ? 'ja' : 'en';
  return browser.find((l) => l.trim() !== '')?.toLowerCase().startsWith('ja') ? 'ja' : 'en';
}

let current: Lang = 'en';

export function setLang(lang: Lang): void {
  current = lang;
}

export function lang(): Lang {
  return current;
}

export function t(key: Key): string {
  return (current === 'ja' ? JA : EN)[key];
}

/** ``t(key)`` with each ``{name}`` replaced by ``vars[name]``. */
export function tf(key: Key, vars: Record<string, string | number>): string {
  return t(key).replace(/\{(\w+)\}/g, (whole, name: string) => (name in vars ? String(vars[name]) : whole));
}

/** A section label in the page's language (unknown labels as they are). */
export function sectionName(label: string): string {
  return current === 'ja' ? (SECTIONS_JA[label] ?? label) : label;
}

/** Fill the static page (index.html): elements with data-i18n get their text, data-i18n-title their title. */
export function translatePage(doc: Document): void {
  doc.documentElement.lang = current;
  doc.querySelectorAll<HTMLElement>('[data-i18n]').forEach((el) => {
    el.textContent = t(el.dataset.i18n as Key);
  });
  doc.querySelectorAll<HTMLElement>('[data-i18n-title]').forEach((el) => {
    el.title = t(el.dataset.i18nTitle as Key);
  });
}
