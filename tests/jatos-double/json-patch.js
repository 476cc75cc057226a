/*
 * JSON Patch (RFC 6902) and JSON Pointer (RFC 6901) for the JATOS double: the batch session's
 * patches are applied with it on both sides, as JATOS applies them with zjsonpatch
 * (BatchActionHandler) and jatos.js with fast-json-patch. Operations: add, remove, replace,
 * move, copy, test. A patch applies as a whole or not at all (it works on a copy) and throws
 * with the reason when an operation cannot apply (missing parent, missing target, failed test).
 * A plain script: served ahead of the double's jatos.js, and run in a `vm` by server.ts.
 */
/* exported jsonpatch */
var jsonpatch = (function () {
  'use strict';

  function tokens(pointer) {
    if (pointer === '') return [];
    if (pointer.charAt(0) !== '/') throw new Error('Invalid JSON pointer: ' + pointer);
    return pointer.slice(1).split('/').map(function (t) { return t.replace(/~1/g, '/').replace(/~0/g, '~'); });
  }

  function has(container, key) {
    return Array.isArray(container) ? /^(0|[1-9][0-9]*)$/.test(key) && Number(key) < container.length : Object.prototype.hasOwnProperty.call(container, key);
  }

  function getValueByPointer(document, pointer) {
    var value = document;
    var path = tokens(pointer);
    for (var i = 0; i < path.length; i++) {
      if (value === null || typeof value !== 'object' || !has(value, path[i])) return undefined;
      value = value[path[i]];
    }
    return value;
  }

  /* The container of the pointer's target and the target's key; throws when the container is missing. */
  function locate(document, pointer) {
    var path = tokens(pointer);
    var key = path.pop();
    var parent = getValueByPointer(document, path.map(function (t) { return '/' + t.replace(/~/g, '~0').replace(/\//g, '~1'); }).join(''));
    if (parent === null || typeof parent !== 'object') throw new Error('Missing parent of ' + pointer);
    return { parent: parent, key: key };
  }

  function equal(a, b) {
    return JSON.stringify(canonical(a)) === JSON.stringify(canonical(b));
  }

  function canonical(value) {
    if (Array.isArray(value)) return value.map(canonical);
    if (value === null || typeof value !== 'object') return value;
    var out = {};
    Object.keys(value).sort().forEach(function (k) { out[k] = canonical(value[k]); });
    return out;
  }

  function add(document, pointer, value) {
    if (pointer === '') return value;
    var at = locate(document, pointer);
    if (Array.isArray(at.parent)) {
      var index = at.key === '-' ? at.parent.length : Number(at.key);
      if (!/^(0|[1-9][0-9]*|-)$/.test(at.key) || index > at.parent.length) throw new Error('Index out of bounds: ' + pointer);
      at.parent.splice(index, 0, value);
    } else at.parent[at.key] = value;
    return document;
  }

  function remove(document, pointer) {
    if (pointer === '') throw new Error('Cannot remove the whole document');
    var at = locate(document, pointer);
    if (!has(at.parent, at.key)) throw new Error('Missing field ' + pointer);
    if (Array.isArray(at.parent)) at.parent.splice(Number(at.key), 1);
    else delete at.parent[at.key];
    return document;
  }

  function apply(document, operation) {
    var op = operation.op;
    var path = operation.path;
    if (typeof path !== 'string') throw new Error('Patch operation without a path');
    if (op === 'add') return add(document, path, clone(operation.value));
    if (op === 'remove') return remove(document, path);
    if (op === 'replace') {
      if (path !== '' && getValueByPointer(document, path) === undefined) throw new Error('Missing field ' + path);
      return add(path === '' ? document : remove(document, path), path, clone(operation.value));
    }
    if (op === 'test') {
      if (!equal(getValueByPointer(document, path), operation.value)) throw new Error('Test failed at ' + path);
      return document;
    }
    if (op === 'move' || op === 'copy') {
      var value = getValueByPointer(document, operation.from);
      if (value === undefined) throw new Error('Missing field ' + operation.from);
      if (op === 'move' && (path + '/').indexOf(operation.from + '/') === 0 && path !== operation.from) throw new Error('Cannot move into a child of ' + operation.from);
      return add(op === 'move' ? remove(document, operation.from) : document, path, clone(value));
    }
    throw new Error('Unknown patch operation ' + op);
  }

  function clone(value) {
    return value === undefined ? undefined : JSON.parse(JSON.stringify(value));
  }

  /* The patched copy of `document`; `document` itself is left as it was. */
  function applyPatch(document, patches) {
    return patches.reduce(apply, clone(document));
  }

  return { applyPatch: applyPatch, getValueByPointer: getValueByPointer, clone: clone };
})();
