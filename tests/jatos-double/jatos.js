/*
 * jatos.js test double: the part of JATOS 3.11.3's jatos.js (JATOS/JATOS
 * modules/publix/public/javascripts/jatos.js, jatos-js/src/result-data.js,
 * jatos-js/src/study-run.js, and its batch-channel module, createChannels) that Mocap
 * Perception Lab uses, written anew against tests/jatos-double/server.ts. Same URLs (relative to the component page
 * `/publix/<studyResultUuid>/<componentUuid>/start`), methods and bodies as the real one; its
 * requests go one at a time in order, like jatos.js's HTTP loop.
 *
 * The batch channel as createChannels has it: opened after initData and before `onLoad`
 * (`{"action":"READY"}` on open; open once `OPENED` brought the data and version); every
 * message with `patches` or `data` updates the local copy and one with `version` the version;
 * `jatos.batchSession` reads the local copy (get, getAll, find, test, defined) and sends one
 * JSON Patch operation per call (add, set, setAll, remove, replace, copy, move) as
 * `{ action: "SESSION", id, patches, version, versioning: jatos.batchSessionVersioning }`,
 * resolved by `SESSION_ACK`, rejected with the `errorMsg` of `SESSION_FAIL` or after
 * `jatos.channelSendingTimeoutTime`; with versioning on only one patch may be pending. Left
 * out: reopening with backoff, heartbeats, group channels. Like jatos.js it uses the global
 * `jsonpatch` of fast-json-patch's browser bundle (served ahead of this file): `applyPatch`
 * on the local copy for received patches (taking its `newDocument`), `getValueByPointer` for
 * get/find/test/defined, so a pointer through a missing field throws as it does in jatos.js.
 */
/* global window, document, fetch, URL, URLSearchParams, WebSocket, jsonpatch */
var jatos = {};
window.jatos = jatos;

(function () {
  'use strict';

  jatos.version = '3.11.3-double';
  jatos.httpTimeout = 30000;
  jatos.httpRetry = 5;
  jatos.httpRetryWait = 1000;
  jatos.studyJsonInput = {};
  jatos.studyInput = {};
  jatos.componentJsonInput = {};
  jatos.componentInput = {};
  jatos.componentList = [];
  jatos.componentPos = null;
  jatos.studyLength = null;
  jatos.studySessionData = {};
  jatos.urlQueryParameters = {};
  jatos.channelSendingTimeoutTime = 10000;
  jatos.batchSessionVersioning = true;

  var initialized = false;
  var onLoadFired = false;
  var starting = false;
  var ending = false;
  var queue = Promise.resolve();
  var busy = 0;
  var batchChannel = null;
  var batchSessionData = {};
  var batchSessionVersion = null;
  var batchSessionCounter = 0;
  var pendingVersionedPatch = false;
  var batchSessionTimeouts = {};

  function getURL(path) {
    return new URL(path, window.location.href).toString();
  }

  function wait(ms) {
    return new Promise(function (resolve) { setTimeout(resolve, ms); });
  }

  /* One request, retried on network errors and 5xx like jatos.js's HTTP loop; a 4xx fails at once. */
  function request(options) {
    var attempt = function (left) {
      var controller = new AbortController();
      var timer = setTimeout(function () { controller.abort(); }, jatos.httpTimeout);
      var headers = { 'X-Requested-With': 'XMLHttpRequest' };
      if (options.contentType) headers['Content-Type'] = options.contentType;
      return fetch(options.url, { method: options.method, headers: headers, body: options.data, signal: controller.signal, credentials: 'same-origin' })
        .then(function (response) {
          clearTimeout(timer);
          if (response.ok) return response.text();
          return response.text().then(function (text) {
            var error = new Error(response.status + ' ' + (text || response.statusText));
            error.status = response.status;
            throw error;
          });
        })
        .catch(function (error) {
          clearTimeout(timer);
          if ((error.status === undefined || error.status >= 500) && left > 0) return wait(jatos.httpRetryWait).then(function () { return attempt(left - 1); });
          throw error.status === undefined ? new Error('Network error: ' + error.message) : error;
        });
    };
    return attempt(jatos.httpRetry);
  }

  /* Queues a request behind the earlier ones; callbacks as in jatos.js (onSuccess, onError). */
  function send(options, onSuccess, onError) {
    busy++;
    var result = queue.then(function () { return request(options); });
    queue = result.then(function () { busy--; }, function () { busy--; });
    return result.then(
      function (text) { if (onSuccess) onSuccess(text); return text; },
      function (error) { if (onError) onError(error.message); throw error.message; }
    );
  }

  function whenIdle(callback) {
    var check = function () { if (busy === 0) callback(); else queue.then(check, check); };
    check();
  }

  function readIdCookie() {
    var row = document.cookie.split('; ').filter(function (r) { return r.indexOf('JATOS_ID') === 0; })
      .find(function (r) { return decodeURIComponent(r).indexOf(jatos.studyResultUuid) !== -1; });
    if (!row) return console.error('readIdCookie: JATOS ID cookie for current studyResultUuid not found.');
    new URLSearchParams(decodeURIComponent(row.substring(row.indexOf('=') + 1))).forEach(function (value, key) { jatos[key] = value; });
    jatos.componentPos = parseInt(jatos.componentPos, 10);
  }

  function parseInput(text) {
    return typeof text === 'string' && text !== '' ? JSON.parse(text) : {};
  }

  function init() {
    jatos.studyResultUuid = window.location.pathname.split('/').reverse()[2];
    readIdCookie();
    request({ url: getURL('initData'), method: 'GET' }).then(function (text) {
      var initData = JSON.parse(text);
      jatos.studySessionData = initData.studySessionData ? JSON.parse(initData.studySessionData) : {};
      jatos.studyProperties = initData.studyProperties;
      jatos.studyJsonInput = jatos.studyInput = parseInput(initData.studyProperties.studyInput);
      delete jatos.studyProperties.studyInput;
      jatos.batchProperties = initData.batchProperties;
      jatos.componentList = initData.componentList;
      jatos.studyLength = initData.componentList.length;
      jatos.componentProperties = initData.componentProperties;
      jatos.componentJsonInput = jatos.componentInput = parseInput(initData.componentProperties.componentInput);
      delete jatos.componentProperties.componentInput;
      jatos.urlQueryParameters = initData.urlQueryParameters;
      jatos.studyCode = initData.studyCode;
    }, function (error) {
      console.error(error.message);
    }).then(openBatchChannel).then(function () {
      initialized = true;
      readyForOnLoad();
    });
  }

  /* Resolves once the channel has the batch session (OPENED), or when it could not open. */
  function openBatchChannel() {
    return new Promise(function (resolve) {
      var url = new URL(getURL('../batch/open'));
      url.protocol = url.protocol === 'https:' ? 'wss:' : 'ws:';
      var channel = new WebSocket(url.toString());
      batchChannel = channel;
      channel.onopen = function () { channel.send('{"action":"READY"}'); };
      channel.onmessage = function (event) {
        if (handleBatchMsg(event.data)) resolve();
      };
      channel.onerror = function () {
        console.error('Batch channel error');
        resolve();
      };
      channel.onclose = function () {
        batchSessionData = {};
        batchSessionVersion = null;
        resolve();
      };
    });
  }

  /* True when the message brought a version (the channel is then open). */
  function handleBatchMsg(text) {
    var msg = JSON.parse(text);
    if (msg.heartbeat !== undefined) return false;
    if (msg.patches !== undefined) {
      var patched = jsonpatch.applyPatch(batchSessionData, msg.patches);
      if (patched && patched.newDocument !== undefined) batchSessionData = patched.newDocument;
    }
    if (msg.data !== undefined) batchSessionData = msg.data === null ? {} : msg.data;
    if (msg.version !== undefined) batchSessionVersion = msg.version;
    var pending = batchSessionTimeouts[msg.id];
    if (msg.action === 'SESSION_ACK' && pending) pending.settle(true, 'Batch session update successful');
    if (msg.action === 'SESSION_FAIL' && pending) pending.settle(false, msg.errorMsg || 'Batch session update failed');
    if (msg.action === 'ERROR') console.error(msg.errorMsg);
    return msg.version !== undefined;
  }

  function sendBatchSessionPatch(patch, onSuccess, onError) {
    var fail = function (error) {
      if (onError) onError(error);
      return Promise.reject(error);
    };
    if (!batchChannel || batchChannel.readyState !== batchChannel.OPEN) return fail("Can't send batch session patch. No open batch channel.");
    var versioning = !!jatos.batchSessionVersioning;
    if (versioning && pendingVersionedPatch) return fail('Can send only one batch session patch at a time.');
    var id = batchSessionCounter++;
    if (versioning) pendingVersionedPatch = true;
    return new Promise(function (resolve, reject) {
      var timer = setTimeout(function () { batchSessionTimeouts[id].settle(false, 'Timeout sending session patch'); }, jatos.channelSendingTimeoutTime);
      batchSessionTimeouts[id] = {
        settle: function (ok, message) {
          clearTimeout(timer);
          delete batchSessionTimeouts[id];
          if (versioning) pendingVersionedPatch = false;
          if (ok) {
            if (onSuccess) onSuccess(message);
            resolve(message);
          } else {
            if (onError) onError(message);
            reject(message);
          }
        },
      };
      try {
        batchChannel.send(JSON.stringify({ action: 'SESSION', id: id, patches: [patch], version: batchSessionVersion, versioning: versioning }));
      } catch (error) {
        batchSessionTimeouts[id].settle(false, error.message);
      }
    });
  }

  function patchOf(op, path, value, from) {
    var patch = { op: op, path: path };
    if (value !== undefined) patch.value = value;
    if (from !== undefined) patch.from = from;
    return patch;
  }

  /* A copy of JSON data; undefined stays undefined (fast-json-patch's deepClone would give null). */
  function cloneJson(value) {
    return value === undefined ? undefined : JSON.parse(JSON.stringify(value));
  }

  jatos.batchSession = {
    get: function (name) { return cloneJson(jsonpatch.getValueByPointer(batchSessionData, '/' + name)); },
    getAll: function () { return cloneJson(batchSessionData); },
    find: function (path) { return cloneJson(jsonpatch.getValueByPointer(batchSessionData, path)); },
    test: function (path, value) { return jsonpatch.getValueByPointer(batchSessionData, path) === value; },
    defined: function (path) { return jsonpatch.getValueByPointer(batchSessionData, path) !== undefined; },
    add: function (path, value, onSuccess, onError) { return sendBatchSessionPatch(patchOf('add', path, value), onSuccess, onError); },
    set: function (name, value, onSuccess, onError) { return sendBatchSessionPatch(patchOf('add', '/' + name, value), onSuccess, onError); },
    setAll: function (value, onSuccess, onError) { return sendBatchSessionPatch(patchOf('replace', '', value), onSuccess, onError); },
    remove: function (path, onSuccess, onError) { return sendBatchSessionPatch(patchOf('remove', path), onSuccess, onError); },
    replace: function (path, value, onSuccess, onError) { return sendBatchSessionPatch(patchOf('replace', path, value), onSuccess, onError); },
    copy: function (from, path, onSuccess, onError) { return sendBatchSessionPatch(patchOf('copy', path, undefined, from), onSuccess, onError); },
    move: function (from, path, onSuccess, onError) { return sendBatchSessionPatch(patchOf('move', path, undefined, from), onSuccess, onError); },
  };

  function readyForOnLoad() {
    if (!onLoadFired && initialized) {
      onLoadFired = true;
      window.dispatchEvent(new Event('jatosOnLoad'));
    }
  }

  jatos.onLoad = function (callback) {
    if (onLoadFired) callback();
    else {
      window.addEventListener('jatosOnLoad', callback);
      readyForOnLoad();
    }
  };
  jatos.onload = jatos.onLoad;

  /* POST resultData appends; (jatos.submitResultData's PUT replaces, and this app never uses it). */
  jatos.appendResultData = function (resultData, onSuccess, onError) {
    if (resultData === Object(resultData)) resultData = JSON.stringify(resultData);
    return send({ url: getURL('resultData'), method: 'POST', data: resultData, contentType: 'text/plain; charset=UTF-8' }, onSuccess, onError);
  };

  jatos.setStudySessionData = function (data, onSuccess, onError) {
    jatos.studySessionData = data;
    return send({ url: getURL('../studySessionData'), method: 'POST', data: JSON.stringify(data), contentType: 'text/plain; charset=UTF-8' }, onSuccess, onError);
  };

  jatos.startComponent = function (componentUuid, resultData) {
    if (!initialized) return console.error('jatos.js not yet initialized');
    if (starting) return console.warn('Can start only one component at the same time');
    if (ending) return console.warn("Can't start component if study already ended.");
    starting = true;
    if (resultData) jatos.appendResultData(resultData);
    jatos.setStudySessionData(jatos.studySessionData);
    whenIdle(function () { window.location.href = getURL('../' + componentUuid + '/start'); });
  };

  jatos.startNextComponent = function (resultData) {
    var lastActive = jatos.componentList.slice().reverse().find(function (c) { return c.active; });
    if (jatos.componentPos >= lastActive.position) return resultData ? jatos.endStudy(resultData, true) : jatos.endStudy(true);
    for (var i = jatos.componentPos; i < jatos.componentList.length; i++) {
      if (jatos.componentList[i].active) return jatos.startComponent(jatos.componentList[i].uuid, resultData);
    }
  };

  /* Accepts (successful, message) or (resultData, successful, message), as jatos.js does. */
  function endArguments(a, b, c) {
    if (typeof a === 'string' || (typeof a === 'object' && a !== null)) return { resultData: a, successful: b, message: c };
    if (typeof a === 'boolean') return { successful: a, message: b };
    return {};
  }

  function endUrl(args) {
    var query = {};
    if (typeof args.successful === 'boolean') query.successful = String(args.successful);
    if (typeof args.message === 'string') query.message = args.message;
    var encoded = new URLSearchParams(query).toString();
    return getURL('../end') + (encoded ? '?' + encoded : '');
  }

  jatos.endStudy = function (a, b, c) {
    if (!initialized) return console.error('jatos.js not yet initialized');
    if (ending) return console.warn('Can end/abort study only once');
    ending = true;
    var args = endArguments(a, b, c);
    if (args.resultData) jatos.appendResultData(args.resultData);
    whenIdle(function () { window.location.href = endUrl(args); });
  };

  jatos.endStudyWithoutRedirect = function (a, b, c) {
    if (!initialized) return Promise.reject('jatos.js not yet initialized.');
    if (ending) return Promise.reject('Can end/abort study only once.');
    ending = true;
    var args = endArguments(a, b, c);
    if (args.resultData) jatos.appendResultData(args.resultData);
    return send({ url: endUrl(args), method: 'GET' });
  };

  jatos.endStudyAndRedirect = function (url, a, b, c) {
    jatos.endStudyWithoutRedirect(a, b, c).then(function () { window.location.href = url; });
  };

  init();
})();
